"""Editing on the map in a real browser: dragging a waypoint (recoloured during the drag, one undo
step), inserting a waypoint on a segment, dragging a hazard's radius, and an edit of waypoints a colleague changed."""
import re

import pytest
from playwright.sync_api import expect


import ui
from ui import eventually, server_with_users


@pytest.fixture(scope="module")
def server(request, tmp_path_factory):
    s = server_with_users(request, pat="planner")
    return s


def open_fresh(browser, server, name, waypoints, hazards=()):
    return ui.open_fresh(browser, server, "pat", name, waypoints, hazards)


def world_to_screen(page, x, y):
    """Where world (x, y) is on screen: the 100 m terrain is fitted into the canvas, centred."""
    box = page.get_by_role("img", name="Overhead view of the terrain").bounding_box()
    scale = min(box["width"] / 100, box["height"] / 100)
    return (box["x"] + box["width"] / 2 + (x - 50) * scale, box["y"] + box["height"] / 2 - (y - 50) * scale)


def api_waypoints(server, plan_id):
    with server.client() as c:
        return [(w["x"], w["y"]) for w in c.get(f"/api/plans/{plan_id}/waypoints").json()["waypoints"]]


def api_hazards(server, plan_id):
    with server.client() as c:
        return c.get(f"/api/plans/{plan_id}/hazards").json()


NEXT_FRAME = "() => new Promise(done => requestAnimationFrame(() => done()))"


def drag(page, start, end, steps=15, after_step=None):
    """Drag with the mouse from world point ``start`` to world point ``end`` in ``steps`` moves, each in an
    animation frame of its own, calling ``after_step(k)`` after move k (the button is still down).

    Each move goes to where its world point is on screen at that moment, as a hand follows the map:
    the page's layout may still shift while the path is recoloured during the drag (docs/testing.md)."""
    page.mouse.move(*world_to_screen(page, *start))
    page.mouse.down()
    for k in range(1, steps + 1):
        f = k / steps
        page.mouse.move(*world_to_screen(page, start[0] + (end[0] - start[0]) * f, start[1] + (end[1] - start[1]) * f))
        page.evaluate(NEXT_FRAME)
        if after_step:
            after_step(k)
    page.mouse.up()


def test_dragging_a_waypoint_recolours_during_the_drag_and_undoes_in_one_step(browser, server):
    page, plan = open_fresh(browser, server, "Drag drive", [(20, 20), (50, 20), (80, 20)], [(50, 45, 3.0, "rock")])
    check = page.get_by_role("region", name="Path check")
    expect(check.get_by_role("button", name=re.compile(r"^collision"))).to_have_count(0)  # clear of the rock
    page.evaluate("performance.clearMeasures('wits:edit-recoloured')")

    def recoloured(k):  # the path is recoloured from the draft while the mouse is still down: once by
        if k in (3, 6):  # the 3rd move, again by the 6th (if the app recoloured only on release, this fails)
            page.wait_for_function("() => performance.getEntriesByName('wits:edit-recoloured').length >= "
                                   f"{k // 3}")

    drag(page, (50, 20), (50, 45), after_step=recoloured)
    expect(page.get_by_role("button", name="Undo")).to_be_enabled()
    # The waypoint now sits in the rock: the end of one leg and the start of the next collide.
    expect(check.get_by_role("button", name=re.compile(r"^collision"))).to_have_count(1)
    moved = eventually(lambda: api_waypoints(server, plan["id"]), lambda w: abs(w[1][1] - 45) < 0.5)
    assert len(moved) == 3 and abs(moved[1][0] - 50) < 0.5 and abs(moved[1][1] - 45) < 0.5
    with server.client() as c:
        revisions = c.get(f"/api/plans/{plan['id']}").json()["revision"] - plan["revision"]
    assert revisions == 1  # the drag was saved once, on release
    page.get_by_role("button", name="Undo").click()
    expect(check.get_by_role("button", name=re.compile(r"^collision"))).to_have_count(0)
    back = eventually(lambda: api_waypoints(server, plan["id"]), lambda w: abs(w[1][1] - 20) < 1e-6)
    assert abs(back[1][1] - 20) < 1e-6  # one undo goes back past the whole drag


def test_a_click_on_a_segment_inserts_a_waypoint_there(browser, server):
    page, plan = open_fresh(browser, server, "Insert drive", [(20, 20), (80, 20), (80, 80)])
    page.get_by_role("button", name="Add waypoints").click()
    page.mouse.click(*world_to_screen(page, 40, 20.1))  # on the first leg: inserted, not appended
    expect(page.get_by_label("Waypoint 4 X (m)")).to_be_visible()
    got = eventually(lambda: api_waypoints(server, plan["id"]), lambda w: len(w) == 4)
    assert len(got) == 4 and abs(got[1][0] - 40) < 0.5 and abs(got[1][1] - 20) < 0.01
    assert got[3] == (80, 80)
    page.mouse.click(*world_to_screen(page, 30, 70))  # away from the path: appended
    expect(page.get_by_label("Waypoint 5 X (m)")).to_be_visible()
    got = eventually(lambda: api_waypoints(server, plan["id"]), lambda w: len(w) == 5)
    assert abs(got[4][0] - 30) < 0.5


def test_dragging_a_hazard_rim_changes_its_radius(browser, server):
    page, plan = open_fresh(browser, server, "Radius drive", [(20, 20), (80, 20)], [(50, 30, 4.0, "dune")])
    check = page.get_by_role("region", name="Path check")
    expect(check.get_by_role("button", name=re.compile(r"^collision"))).to_have_count(0)
    drag(page, (54, 30), (62, 30))  # rim from 4 m to 12 m
    expect(check.get_by_role("button", name=re.compile(r"^collision"))).to_have_count(1)
    radius = eventually(lambda: api_hazards(server, plan["id"]), lambda h: h[0]["radius"] != 4.0)[0]["radius"]
    assert abs(radius - 12) < 0.5
    page.get_by_role("button", name="Undo").click()
    expect(check.get_by_role("button", name=re.compile(r"^collision"))).to_have_count(0)
    assert eventually(lambda: api_hazards(server, plan["id"]), lambda h: h[0]["radius"] == 4.0)[0]["radius"] == 4.0


def test_an_edit_of_waypoints_a_colleague_changed_meanwhile_is_the_users_choice(browser, server):
    page, plan = open_fresh(browser, server, "Stale drive", [(20, 20), (80, 20)])
    # Cut this browser off the live stream, so it cannot learn of a colleague's change in time.
    page.route_web_socket(re.compile(r".*/events.*"), lambda ws: None)
    page.reload()
    expect(page.get_by_label("Waypoint 2 X (m)")).to_have_value("80.00")

    def colleague_sets(points):
        with server.client() as c:
            version = c.get(f"/api/plans/{plan['id']}/waypoints").json()["version"]
            r = c.put(f"/api/plans/{plan['id']}/waypoints", json={"waypoints": [{"x": x, "y": y} for x, y in points]},
                      headers={"If-Match": f'"v{version}"'})
            assert r.status_code == 200

    colleague_sets([(10, 10), (90, 90)])
    page.get_by_label("Waypoint 2 X (m)").fill("70")
    page.get_by_label("Waypoint 2 X (m)").press("Enter")
    dialog = page.get_by_role("dialog", name=re.compile("changed the waypoints while you edited it"))
    expect(dialog).to_be_visible()
    expect(dialog.get_by_role("list", name="Your version")).to_contain_text("2: 70.0, 20.0")
    expect(dialog.get_by_role("list", name="Their version")).to_contain_text("2: 90.0, 90.0")
    dialog.get_by_role("button", name="Keep theirs").click()
    expect(dialog).to_be_hidden()
    expect(page.get_by_label("Waypoint 2 X (m)")).to_have_value("90.00")  # the colleague's plan is shown
    assert api_waypoints(server, plan["id"]) == [(10, 10), (90, 90)]  # and nothing of ours overwrote it
    expect(page.get_by_role("alert").filter(has_text="Not saved")).to_have_count(0)  # a choice, not a failure

    colleague_sets([(10, 10), (95, 95)])
    page.get_by_label("Waypoint 1 X (m)").fill("12")
    page.get_by_label("Waypoint 1 X (m)").press("Enter")
    expect(dialog).to_be_visible()
    dialog.get_by_role("button", name="Keep mine").click()
    expect(dialog).to_be_hidden()
    # Mine is the change made on the list this browser showed: its first waypoint moved.
    assert eventually(lambda: api_waypoints(server, plan["id"]), lambda w: w[0] == (12, 10)) == [(12, 10), (90, 90)]


def test_a_turn_in_place_into_a_hazard_is_listed_in_the_path_check(browser, server):
    import wits
    from test_turns import spot_only_the_turn_reaches

    waypoints = [(10, 25), (25, 25), (25, 40)]
    x, y = spot_only_the_turn_reaches(waypoints, 90.0, -90.0, wits.rovers.get("m2020").footprint())
    page, plan = open_fresh(browser, server, "Turn drive", waypoints, [(x, y, 0.3, "rock by the corner")])
    check = page.get_by_role("region", name="Path check")
    turn = check.get_by_role("list", name="Turns in place").get_by_role("button")
    expect(turn).to_have_count(1)
    expect(turn).to_contain_text(re.compile(r"turn at waypoint 2 \(-90°\) at 15\.0 m: collision rock by the corner"))
    turn.click()
    assert float(page.get_by_role("slider", name="Playback position").input_value()) == pytest.approx(15.0, abs=0.01)
