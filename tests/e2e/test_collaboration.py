"""Two scientists on one plan, each in their own browser (own cookies): edits to different objects are
both kept without a word; an edit of the hazard a colleague changed meanwhile is the user's choice; an
undo never reverts a colleague's later change; each sees who else is on the plan, where they point and
the route they drag; the History lists the changes, shows a past revision read only, and a planner
restores it. Each browser is cut off from the live stream where the
test needs it to act on what it showed, as a slow network would leave it."""
import re

import pytest
from playwright.sync_api import expect

import ui
from ui import eventually, server_with_users


@pytest.fixture(scope="module")
def server(request):
    return server_with_users(request, cora="scientist", dov="scientist", pim="planner")


def world_to_screen(page, x, y):
    """Where world (x, y) is on screen: the 100 m terrain is fitted into the canvas, centred."""
    box = page.get_by_role("img", name="Overhead view of the terrain").bounding_box()
    scale = min(box["width"] / 100, box["height"] / 100)
    return (box["x"] + box["width"] / 2 + (x - 50) * scale, box["y"] + box["height"] / 2 - (y - 50) * scale)


def two_browsers(browser, server, name, waypoints, hazards):
    """Cora and Dov on a new plan; Dov hears nothing of Cora's changes (no live stream)."""
    cora, plan = ui.open_fresh(browser, server, "cora", name, waypoints, hazards)
    dov = browser.new_page(viewport={"width": 1300, "height": 900})
    dov.route_web_socket(re.compile(r".*/events.*"), lambda ws: None)
    ui.open_plan(dov, server, "dov", name)
    expect(dov.get_by_role("region", name="Path check")).to_contain_text(re.compile(r"\d+\.\d m: safe"))
    return cora, dov, plan


def stored(server, plan_id):
    with server.client() as c:
        state = c.get(f"/api/plans/{plan_id}/state").json()
    return state["hazards"], [(w["x"], w["y"]) for w in state["waypoints"]]


def edit_hazard(page, x, y, **fields):
    page.mouse.click(*world_to_screen(page, x, y))
    dialog = page.get_by_role("dialog", name="Hazard")
    expect(dialog).to_be_visible()
    for label, value in fields.items():
        dialog.get_by_label(label).fill(value)
    dialog.get_by_role("button", name="Save").click()
    return dialog


def test_a_waypoint_move_and_a_colleagues_hazard_edit_are_both_kept(browser, server):
    cora, dov, plan = two_browsers(browser, server, "Collab both kept", [(20, 20), (80, 20)], [(50, 60, 3, "dune")])
    cora.get_by_label("Waypoint 2 X (m)").fill("75")
    cora.get_by_label("Waypoint 2 X (m)").press("Enter")
    eventually(lambda: stored(server, plan["id"]), lambda s: s[1][1] == (75, 20))
    # Dov saw the plan before Cora's move, and never heard of it: his edit is of another object.
    dialog = edit_hazard(dov, 50, 60, Comment="dune, soft")
    expect(dialog).to_be_hidden()
    hazards, waypoints = eventually(lambda: stored(server, plan["id"]), lambda s: s[0][0]["comment"] == "dune, soft")
    assert hazards[0]["comment"] == "dune, soft" and waypoints == [(20, 20), (75, 20)]
    for page in (cora, dov):
        expect(page.get_by_role("dialog", name=re.compile("while you edited it"))).to_have_count(0)
        expect(page.get_by_role("alert").filter(has_text="Not saved")).to_have_count(0)
    expect(cora.get_by_role("region", name="Path check")).to_be_visible()
    # Cora hears of Dov's edit on her stream: her map shows his comment once she opens the hazard.
    cora.mouse.click(*world_to_screen(cora, 50, 60))
    expect(cora.get_by_role("dialog", name="Hazard").get_by_label("Comment")).to_have_value("dune, soft")


def test_the_same_hazard_edited_by_both_is_the_later_ones_choice(browser, server):
    cora, dov, plan = two_browsers(browser, server, "Collab same hazard", [(20, 20), (80, 20)], [(50, 60, 3, "rock")])
    expect(edit_hazard(cora, 50, 60, Comment="cora's rock")).to_be_hidden()
    eventually(lambda: stored(server, plan["id"]), lambda s: s[0][0]["comment"] == "cora's rock")
    edit_hazard(dov, 50, 60, Comment="dov's rock", **{"Radius (m)": "4"})
    choice = dov.get_by_role("dialog", name=re.compile("cora changed this hazard while you edited it"))
    expect(choice).to_be_visible()
    expect(choice.get_by_role("list", name="Your version")).to_contain_text("dov's rock")
    expect(choice.get_by_role("list", name="Their version")).to_contain_text("cora's rock")
    choice.get_by_role("button", name="Keep mine").click()
    expect(choice).to_be_hidden()
    hazards, _ = eventually(lambda: stored(server, plan["id"]), lambda s: s[0][0]["comment"] == "dov's rock")
    assert hazards[0]["comment"] == "dov's rock" and hazards[0]["radius"] == 4
    # Cora's browser follows the stream: the hazard she opens now is Dov's.
    cora.mouse.click(*world_to_screen(cora, 50, 60))
    expect(cora.get_by_role("dialog", name="Hazard").get_by_label("Comment")).to_have_value("dov's rock")


def test_edit_mine_reopens_the_hazard_window_with_my_edit_on_their_hazard(browser, server):
    cora, dov, plan = two_browsers(browser, server, "Collab edit mine", [(20, 20), (80, 20)], [(50, 60, 3, "rock")])
    expect(edit_hazard(cora, 50, 60, **{"Radius (m)": "5"})).to_be_hidden()
    eventually(lambda: stored(server, plan["id"]), lambda s: s[0][0]["radius"] == 5)
    edit_hazard(dov, 50, 60, Comment="dov's note")
    choice = dov.get_by_role("dialog", name=re.compile("cora changed this hazard"))
    choice.get_by_role("button", name="Edit mine").click()
    window = dov.get_by_role("dialog", name="Hazard")
    expect(window.get_by_label("Comment")).to_have_value("dov's note")  # his edit, not lost
    window.get_by_label("Radius (m)").fill("5")  # and he takes her radius into it
    window.get_by_role("button", name="Save").click()
    expect(window).to_be_hidden()
    hazards, _ = eventually(lambda: stored(server, plan["id"]), lambda s: s[0][0]["comment"] == "dov's note")
    assert hazards[0]["radius"] == 5


def test_an_undo_after_a_colleagues_edit_of_the_same_hazard_asks_first(browser, server):
    cora, dov, plan = two_browsers(browser, server, "Collab undo", [(20, 20), (80, 20)], [(50, 60, 3, "ridge")])
    # Dov edits first (his browser knows nothing of what follows), then Cora changes the same hazard.
    expect(edit_hazard(dov, 50, 60, Comment="dov's ridge")).to_be_hidden()
    eventually(lambda: stored(server, plan["id"]), lambda s: s[0][0]["comment"] == "dov's ridge")
    cora.mouse.click(*world_to_screen(cora, 50, 60))
    cora_dialog = cora.get_by_role("dialog", name="Hazard")
    expect(cora_dialog.get_by_label("Comment")).to_have_value("dov's ridge")  # she heard of it
    cora_dialog.get_by_label("Comment").fill("cora's ridge")
    cora_dialog.get_by_role("button", name="Save").click()
    expect(cora_dialog).to_be_hidden()
    eventually(lambda: stored(server, plan["id"]), lambda s: s[0][0]["comment"] == "cora's ridge")
    # Dov's undo would put "ridge" back over Cora's change: he is asked, and keeping hers changes nothing.
    dov.get_by_role("button", name="Undo").click()
    choice = dov.get_by_role("dialog", name=re.compile("cora changed this hazard"))
    expect(choice).to_be_visible()
    expect(choice.get_by_role("list", name="Your version")).to_contain_text("“ridge”")
    choice.get_by_role("button", name="Keep theirs").click()
    expect(choice).to_be_hidden()
    assert stored(server, plan["id"])[0][0]["comment"] == "cora's ridge"
    expect(dov.get_by_role("alert").filter(has_text="Not saved")).to_have_count(0)


def test_colleagues_see_who_is_on_the_plan_their_pointer_and_their_draft_path(browser, server):
    cora, plan = ui.open_fresh(browser, server, "cora", "Collab presence", [(20, 20), (50, 30), (80, 20)])
    dov = browser.new_page(viewport={"width": 1300, "height": 900})
    ui.open_plan(dov, server, "dov", "Collab presence")
    pim = browser.new_page(viewport={"width": 1300, "height": 900})  # a third: everyone sees the two others
    ui.open_plan(pim, server, "pim", "Collab presence")
    people = dov.get_by_role("list", name="People on this plan")
    expect(people).to_contain_text("cora (scientist)")
    expect(people).to_contain_text("pim (planner)")
    expect(cora.get_by_role("list", name="People on this plan")).to_contain_text("dov (scientist)")
    expect(pim.get_by_role("list", name="People on this plan")).to_contain_text("cora (scientist)")
    cora.mouse.move(*world_to_screen(cora, 30, 70))
    cora.mouse.move(*world_to_screen(cora, 40, 70), steps=4)
    expect(people).to_contain_text(re.compile(r"cora \(scientist\) — pointing at 4\d\.\d, 7\d\.\d"))
    # Cora drags the middle waypoint and holds it: Dov sees her draft path, then the saved route.
    cora.mouse.move(*world_to_screen(cora, 50, 30))
    cora.mouse.down()
    cora.mouse.move(*world_to_screen(cora, 50, 45), steps=8)
    expect(people).to_contain_text("cora (scientist) — dragging the route (3 waypoints)")
    expect(pim.get_by_role("list", name="People on this plan")).to_contain_text("cora (scientist) — dragging")
    cora.mouse.up()
    expect(people).not_to_contain_text("dragging")
    expect(dov.get_by_label("Waypoint 2 Y (m)")).to_have_value(re.compile(r"^4[3-7]\."))
    cora.close()
    expect(people).not_to_contain_text("cora")


def test_the_history_shows_a_past_revision_read_only_and_a_planner_restores_it(browser, server):
    pim, plan = ui.open_fresh(browser, server, "pim", "Collab history", [(20, 20), (80, 20)], [(50, 60, 3, "first")])
    with server.client() as c:  # a colleague's changes after the plan was made
        c.post(f"/api/plans/{plan['id']}/hazards", json={"x": 30, "y": 40, "radius": 2, "comment": "second"})
        r = c.put(f"/api/plans/{plan['id']}/waypoints", json={"waypoints": [{"x": 10, "y": 10}, {"x": 90, "y": 90}]},
                  headers={"If-Match": f'"v{plan["waypoints_version"]}"'})
        assert r.status_code == 200, r.text
    history = pim.get_by_role("list", name="Changes")
    expect(history.get_by_role("listitem").first).to_contain_text("admin: set 2 waypoints")
    expect(history).to_contain_text("admin: added hazard")
    old = plan["revision"]  # the waypoints (20, 20), (80, 20) and the one hazard
    history.get_by_role("link", name=f"View revision {old}").click()
    expect(pim.get_by_text(f"Revision {old}, read only.")).to_be_visible()
    expect(pim.get_by_role("region", name="Path check")).to_contain_text(re.compile(r"60\.0 m: safe"))
    expect(pim.get_by_role("button", name="Add hazard")).to_have_count(0)  # nothing here edits
    pim.get_by_role("button", name="Restore this revision").click()
    expect(pim.get_by_role("toolbar", name="Plan tools")).to_be_visible()  # back on the current plan
    expect(history.get_by_role("listitem").first).to_contain_text(f"pim: restored revision {old}")
    hazards, waypoints = stored(server, plan["id"])
    assert waypoints == [(20, 20), (80, 20)] and [h["comment"] for h in hazards] == ["first"]
    # A scientist may look back, not restore.
    cora = browser.new_page(viewport={"width": 1300, "height": 900})
    ui.open_plan(cora, server, "cora", "Collab history")
    cora.get_by_role("list", name="Changes").get_by_role("link", name=f"View revision {old}").click()
    cora.get_by_role("button", name="Restore this revision").click()
    expect(cora.get_by_role("status").filter(has_text="Not restored")).to_be_visible()
