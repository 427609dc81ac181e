"""The web app under its Content-Security-Policy: logging in, the plan with its overhead view, 3D scene,
plots, path check and live events all work, and the browser reports no violation; an injected inline
script is refused (so the policy is really enforced, and the listener really listens)."""
import re
from pathlib import Path

import pytest
from playwright.sync_api import expect

from ui import make_plan, open_plan, server_with_users

LISTEN = """
window.__violations = [];
document.addEventListener('securitypolicyviolation', (e) => window.__violations.push(
  {directive: e.violatedDirective, blocked: e.blockedURI, sample: e.sample, source: e.sourceFile}));
"""


@pytest.fixture(scope="module")
def server(request, tmp_path_factory):
    if not (Path(__file__).resolve().parents[2] / "frontend" / "dist" / "index.html").exists():
        pytest.fail("the frontend is not built: `make test` builds it first")
    s = server_with_users(request, ana="scientist")
    make_plan(s, "Policed drive", [(20, 30), (60, 30), (80, 60)], [(40, 30, 2.0, "boulder")])
    return s


def test_the_app_works_under_its_policy_without_a_violation(server, browser):
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    page.add_init_script(LISTEN)
    console = []
    page.on("console", lambda m: console.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: console.append(str(e)))
    response = page.goto(server.url)
    policy = response.headers["content-security-policy"]
    assert "script-src 'self';" in policy and "frame-ancestors 'none'" in policy
    open_plan(page, server, "ana", "Policed drive")
    expect(page.get_by_test_id("scene-3d")).to_have_attribute("data-ready", "true", timeout=30_000)
    check = page.get_by_role("region", name="Path check")
    expect(check).to_contain_text("boulder", timeout=30_000)
    swatch = page.locator(".swatch").first  # coloured by a style attribute: needs style-src 'unsafe-inline'
    assert swatch.evaluate("e => getComputedStyle(e).backgroundColor") not in ("", "rgba(0, 0, 0, 0)")
    with server.client() as admin:  # the live events socket (connect-src) brings a colleague's hazard
        plan = next(p for p in admin.get("/api/plans").json() if p["name"] == "Policed drive")
        admin.post(f"/api/plans/{plan['id']}/hazards", json={"x": 70, "y": 45, "radius": 3,
                                                             "comment": "late scarp"})
    expect(check).to_contain_text("late scarp", timeout=10_000)
    assert page.evaluate("window.__violations") == []
    assert not [m for m in console if re.search("Content Security Policy|Refused to", m)], console

    page.evaluate("""() => { const s = document.createElement('script');
                             s.textContent = 'window.__injected = true'; document.body.append(s); }""")
    page.wait_for_function("window.__violations.length > 0")
    assert page.evaluate("window.__injected") is None
    assert [v["directive"] for v in page.evaluate("window.__violations")] == ["script-src-elem"]
