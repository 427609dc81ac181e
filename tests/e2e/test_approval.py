"""Approval in the browser (docs/approval.md): a planner approves the plan and the badge says so; a
scientist sees the status and no buttons; the scientist's edit returns the plan to draft on the
planner's page live; the planner approves again and sends it: sent, with its drive job."""
import re

import pytest
from playwright.sync_api import expect

import ui
from ui import eventually, server_with_users


@pytest.fixture(scope="module")
def server(request):
    return server_with_users(request, pim="planner", cora="scientist")


def status_of(server, plan_id):
    with server.client() as c:
        return c.get(f"/api/plans/{plan_id}/status").json()


def test_approve_edit_approve_again_and_send(browser, server):
    pim, plan = ui.open_fresh(browser, server, "pim", "Approval plan", [(20, 20), (60, 30)], viewport=(1280, 720))
    status = pim.get_by_role("region", name="Status")
    badge = status.get_by_role("status", name="Plan status")
    expect(badge).to_have_text("Draft")
    revision = plan["revision"]
    status.get_by_role("button", name=f"Approve revision {revision}").click()
    expect(badge).to_have_text(f"Approved r{revision} by pim")
    expect(status.get_by_role("button", name="Withdraw approval")).to_be_visible()
    expect(status.get_by_role("button", name=re.compile("^Send revision"))).to_be_visible()
    assert status_of(server, plan["id"])["approved_revision"] == revision
    ui.ARTIFACTS.mkdir(exist_ok=True)
    pim.screenshot(path=ui.ARTIFACTS / "approval-approved-1280x720.png")

    # A scientist sees the status, and has nothing to press.
    cora = browser.new_page(viewport={"width": 1280, "height": 720})
    ui.open_plan(cora, server, "cora", "Approval plan")
    theirs = cora.get_by_role("region", name="Status")
    expect(theirs.get_by_role("status", name="Plan status")).to_have_text(f"Approved r{revision} by pim")
    expect(theirs.get_by_role("button")).to_have_count(0)

    # Her edit ends the approval: the planner's badge says so without a reload.
    cora.get_by_label("Waypoint 2 X (m)").fill("62")
    cora.get_by_label("Waypoint 2 X (m)").press("Enter")
    expect(badge).to_have_text("Draft")
    after = eventually(lambda: status_of(server, plan["id"]), lambda s: s["revision"] > revision)
    assert after["status"] == "draft" and after["revision"] == revision + 1
    history = pim.get_by_role("region", name="History")
    expect(history).to_contain_text("back to draft")

    # Approve the new revision, and send it.
    status.get_by_role("button", name=f"Approve revision {revision + 1}").click()
    expect(badge).to_have_text(f"Approved r{revision + 1} by pim")
    status.get_by_role("button", name=f"Send revision {revision + 1} to the rover").click()
    expect(badge).to_have_text(f"Sent r{revision + 1}")
    sent = status_of(server, plan["id"])
    assert sent["status"] == "sent" and sent["sent_revision"] == revision + 1
    expect(status).to_contain_text(f"drive job {sent['sent_job_id']}")
    expect(status.get_by_role("button")).to_have_count(0)
    expect(theirs.get_by_role("status", name="Plan status")).to_have_text(f"Sent r{revision + 1}")
    with server.client() as c:  # the drive itself is the simulator's tests' business: cancelled here
        assert c.delete(f"/api/jobs/{sent['sent_job_id']}").json()["kind"] == "drive"
    pim.screenshot(path=ui.ARTIFACTS / "approval-sent-1280x720.png")
