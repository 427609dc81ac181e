"""Web benchmark of a new plan and of relief shading (`make bench`, issue 15): the app in headless
Chromium (Playwright, the Debian chromium, viewport 1600x1000) against a real server on loopback.

1. A fresh plan, as a user makes it: on the plan list, the New plan form with a plan name and a seed
   never used (so a new 100 m synthetic terrain, whose images nobody has asked for), Create plan,
   then the plan's link. Per plan: Create -> the plan listed, and the plan open -> overhead view
   drawn (the app's ``wits:plan-open`` measure) and -> 3D first frame (``wits:scene-first-frame``
   minus ``wits:plan-open-start``). Five plans, medians (the issue measured 2.5-5 s for the open).
   Then the same with a seed used before: the form reuses the identical terrain, already prepared.
   Baseline: the last fresh plan opened again in a fresh document (its images cached by the
   server), same run.
2. Orbiting a terrain draped with an ortho (the Gale crater DEM at 1 m with its 0.5 m HiRISE
   orthoimage, tests/data/gale): 4 s continuous left-button drag dispatched in the page, as
   benchmarks/bench_web.py, with relief shading (vertex shades, the default), then with Shade
   relief off on the same page: the baseline, so the difference is the shading's cost.
"""
from __future__ import annotations

import re
import statistics
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))
sys.path.insert(0, str(HERE.parent / "tests" / "e2e"))

from bench_web import bench_browser, open_fresh, open_times  # noqa: E402
from page_orbit import orbit_in_page  # noqa: E402
from playwright.sync_api import expect  # noqa: E402
from server import upload_ready  # noqa: E402
from ui import log_in  # noqa: E402

FRESH, ORBIT_S = 5, 4.0
GALE = HERE.parent / "tests" / "data" / "gale"


def drawn_times(page):
    """(overhead drawn, 3D first frame) of the latest plan open, in seconds, once both are drawn."""
    expect(page.get_by_test_id("overhead-view")).to_have_attribute("data-ready", "true", timeout=60_000)
    expect(page.get_by_test_id("scene-3d")).to_have_attribute("data-ready", "true", timeout=60_000)
    return open_times(page)[:2]


def create_and_open(page, url, name, seed):
    """Make a plan with the New plan form and open it: (create, overhead, 3D) in seconds."""
    page.goto(f"{url}/#/")
    plans = page.get_by_role("list", name="Plans")
    expect(plans).to_be_visible()
    page.get_by_label("Plan name").fill(name)
    page.get_by_label("Terrain seed").fill(str(seed))
    t0 = time.perf_counter()
    page.get_by_role("button", name="Create plan").click()
    link = plans.get_by_role("link", name=name, exact=True)
    expect(link).to_be_visible(timeout=120_000)
    created = time.perf_counter() - t0
    link.click()
    return (created, *drawn_times(page))


def row(label, runs):
    c, o, s = (statistics.median(v) for v in zip(*runs))
    print(f"  {label:34s} create {c:5.2f} s   overhead drawn {o:5.2f} s (max {max(r[1] for r in runs):.2f})"
          f"   3D first frame {s:5.2f} s (max {max(r[2] for r in runs):.2f})")


def bench_fresh(page, url):
    log_in(page, "bench")
    fresh = [create_and_open(page, url, f"Fresh {i}", 7100 + i) for i in range(FRESH)]
    reused = [create_and_open(page, url, f"Reused {i}", 7100 + i) for i in range(FRESH)]
    pid = re.search(r"#/plans/(\d+)", page.url).group(1)
    again = []
    for _ in range(FRESH):
        open_fresh(page, url, pid)
        again.append((0.0, *drawn_times(page)))
    print(f"a new plan from the New plan form (100 m synthetic terrain at 0.1 m), median of {FRESH}:")
    row("new seed (a new terrain)", fresh)
    row("seed used before (terrain reused)", reused)
    print(f"  baseline: the last plan reopened    overhead drawn {statistics.median(a[1] for a in again):5.2f} s"
          f"   3D first frame {statistics.median(a[2] for a in again):5.2f} s")


def bench_relief(page, url, pid):
    """Orbits with shading on and off, alternately (twice each), so drift in the machine's load
    falls on both."""
    open_fresh(page, url, pid)
    scene = page.get_by_test_id("scene-3d")
    expect(scene).to_have_attribute("data-relief", "vertex")
    shade = page.get_by_role("button", name="Shade relief")
    runs = {"vertex": [], "image": []}
    for _ in range(2):
        for mode in ("vertex", "image"):
            if scene.get_attribute("data-relief") != mode:
                shade.click()
                expect(scene).to_have_attribute("data-relief", mode)
            page.wait_for_timeout(500)
            runs[mode].append(orbit_in_page(page, ORBIT_S))
    lit, flat = (statistics.median(r[0] for r in runs[m]) for m in ("vertex", "image"))
    gap = {m: statistics.median(r[1] for r in runs[m]) for m in runs}
    print(f"orbit the Gale plan (DEM 1 m, HiRISE ortho 0.5 m), {ORBIT_S:.0f} s drags, {runs['vertex'][0][2]} px "
          f"canvas, median of 2 each:")
    print(f"  relief shading on     {lit:5.1f} fps, median {gap['vertex']:5.1f} ms between frames   (target >= 30 fps)")
    print(f"  baseline, shading off {flat:5.1f} fps, median {gap['image']:5.1f} ms   (ratio {lit / flat:.2f})")


def main():
    with bench_browser() as (server, c, page):
        gale = upload_ready(c, "Gale", {"dem": GALE / "gale_dem_1m.tif", "ortho": GALE / "gale_ortho_0.5m.tif"})
        plan = c.post("/api/plans", json={"name": "Gale relief", "terrain_id": gale["id"]})
        plan.raise_for_status()
        bench_fresh(page, server.url)
        bench_relief(page, server.url, plan.json()["id"])


if __name__ == "__main__":
    main()
