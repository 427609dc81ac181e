"""Route repair: a path through hazards or past the rover's limits becomes an all-safe one.

Every repaired path is judged by an independent ``wits.simulate`` of its waypoints: every sample
safe, no pose flag, every turn in place safe; lengths against the straight distance or against
hand-computed bounds of the shortest way round.
"""
import math

import numpy as np
import pytest

import wits

ROVER = wits.rovers.get("m2020")
FX0, FX1, FY = ROVER.footprint()
REACH = math.hypot(max(-FX0, FX1), FY)  # farthest footprint point from the rover's centre
INNER = min(-FX0, FX1, FY)              # the largest disk about the centre inside the footprint
FLAT = wits.Terrain.from_array(np.zeros((400, 400)), cell_size=0.1)  # 40 m × 40 m, z = 0


def judge(terrain, waypoints, hazards, **settings):
    """The independent verdict: (all samples safe, no violations, all turns safe and in limits)."""
    r = wits.simulate(terrain, ROVER, waypoints, hazards, **settings)
    return (bool((r.samples.hazard_class == "safe").all()), r.summary["violations"] == 0,
            all(t["class"] == "safe" and not t["flags"] for t in r.turns))


def hazard_field(seed, start, goal, n=12):
    """Boulders scattered in a band across the middle of the straight line start → goal."""
    rng = np.random.default_rng(seed)
    d = np.subtract(goal, start)
    normal = np.array([-d[1], d[0]]) / np.hypot(*d)
    out = []
    for f, off, r in zip(rng.uniform(0.3, 0.7, n), rng.uniform(-12, 12, n), rng.uniform(0.4, 1.0, n)):
        c = np.add(start, f * d) + off * normal
        out.append(wits.Hazard(x=float(c[0]), y=float(c[1]), radius=float(r), comment="boulder"))
    # One on the line itself, so the straight drive is never already safe.
    mid = np.add(start, 0.5 * d)
    out.append(wits.Hazard(x=float(mid[0]), y=float(mid[1]), radius=1.0, comment="on the line"))
    return out


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_a_path_through_a_hazard_field_on_seeded_terrain_becomes_all_safe(seed):
    terrain = wits.Terrain.synthetic(seed=seed, size_m=60.0, cell_size=0.1)
    start, goal = (8.0, 30.0), (52.0, 30.0)
    hazards = hazard_field(seed, start, goal)
    assert judge(terrain, [start, goal], hazards)[0] is False  # the straight drive is not safe
    fix = wits.repair_route(terrain, ROVER, [start, goal], hazards)
    assert fix.ok, fix.message
    assert fix.waypoints[0] == start and fix.waypoints[-1] == goal
    assert judge(terrain, fix.waypoints, hazards) == (True, True, True)
    straight = math.dist(start, goal)
    length = sum(math.dist(a, b) for a, b in zip(fix.waypoints, fix.waypoints[1:]))
    assert fix.length_m == pytest.approx(length) and straight <= length <= 1.5 * straight
    assert fix.original_length_m == pytest.approx(straight)
    assert len(fix.waypoints) <= 8
    assert fix.blocked_at is None and fix.message == ""


def tangent_path(d, rho):
    """Shortest way between two points 2d apart past a disk of radius rho midway: tangent, arc, tangent."""
    return 2 * math.sqrt(d * d - rho * rho) + rho * (math.pi - 2 * math.acos(rho / d))


def test_the_way_round_one_boulder_is_close_to_the_shortest():
    # Any safe centre keeps r + safe + INNER from the boulder's centre (else the footprint comes
    # within the safe distance), and any centre beyond r + safe + REACH is safe at every heading:
    # the shortest safe way lies between the two tangent paths.
    r, safe = 2.0, 1.0
    boulder = [wits.Hazard(x=20, y=20, radius=r)]
    fix = wits.repair_route(FLAT, ROVER, [(10, 20), (30, 20)], boulder, step=0.05, safe_distance=safe)
    assert fix.ok and judge(FLAT, fix.waypoints, boulder) == (True, True, True)
    low, high = tangent_path(10, r + safe + INNER), tangent_path(10, r + safe + REACH)
    assert low <= fix.length_m <= 1.03 * high
    assert len(fix.waypoints) <= 6


def mound(size_m=60.0, cell=0.1, height=4.0, sigma=3.0, centre=(30.0, 30.0)):
    """Flat ground with a Gaussian mound: slopes up to 0.61 * height / sigma (39° here), past the 30° tilt limit."""
    n = int(size_m / cell)
    c = (np.arange(n) + 0.5) * cell
    x, y = np.meshgrid(c, c[::-1])  # row 0 is the northern edge
    z = height * np.exp(-((x - centre[0]) ** 2 + (y - centre[1]) ** 2) / (2 * sigma ** 2))
    return wits.Terrain.from_array(z, cell_size=cell)


def test_a_path_over_ground_past_the_limits_goes_round_it():
    terrain = mound()
    start, goal = (10.0, 30.0), (50.0, 30.0)
    before = wits.simulate(terrain, ROVER, [start, goal])
    assert before.summary["flag_counts"]["tilt"] > 0  # straight over the top tilts too far
    fix = wits.repair_route(terrain, ROVER, [start, goal])
    assert fix.ok, fix.message
    assert judge(terrain, fix.waypoints, []) == (True, True, True)
    assert 40.0 <= fix.length_m <= 1.5 * 40.0 and len(fix.waypoints) <= 8
    # It goes round: some waypoint stands off the mound's top by more than its steep flank.
    assert max(abs(y - 30.0) for _, y in fix.waypoints) > 3.0


def ring(centre, radius=7.0, n=24, size=1.0):
    return [wits.Hazard(x=centre[0] + radius * math.cos(a), y=centre[1] + radius * math.sin(a), radius=size,
                        comment=f"ring {k}") for k, a in enumerate(np.linspace(0, 2 * math.pi, n, endpoint=False))]


def test_a_walled_in_goal_has_no_path_and_says_where_it_is_blocked():
    terrain = wits.Terrain.synthetic(seed=1, size_m=60.0, cell_size=0.1)
    goal = (45.0, 30.0)
    walls = ring(goal)  # boulders 1.0 m across gaps: the rover's 2.8 m footprint cannot pass
    fix = wits.repair_route(terrain, ROVER, [(10.0, 30.0), goal], walls)
    assert fix.ok is False and fix.waypoints == [] and fix.result is None and fix.length_m is None
    assert fix.message.startswith("no safe path") and "ring" in fix.message
    # Blocked outside the ring, at most a footprint plus the safe distance beyond it.
    gap = math.dist(fix.blocked_at, goal)
    assert 7.0 + 1.0 <= gap <= 7.0 + 1.0 + 1.0 + REACH + 1.0


def test_a_start_inside_a_hazard_is_blocked_at_the_start():
    fix = wits.repair_route(FLAT, ROVER, [(10, 20), (30, 20)], [wits.Hazard(x=10.5, y=20, radius=1.0, comment="pit")])
    assert not fix.ok and fix.blocked_at == (10.0, 20.0)
    assert "the start" in fix.message and "'pit'" in fix.message


def test_a_goal_off_the_terrain_is_blocked_at_the_goal():
    fix = wits.repair_route(FLAT, ROVER, [(10, 20), (39.5, 20)])  # wheels would stand past the 40 m edge
    assert not fix.ok and fix.blocked_at == (39.5, 20.0)
    assert "the goal" in fix.message and "off_terrain" in fix.message


def test_keep_waypoints_passes_through_the_intermediate_waypoint():
    terrain = wits.Terrain.synthetic(seed=2, size_m=60.0, cell_size=0.1)
    via = (30.0, 24.0)
    route = [(8.0, 30.0), via, (52.0, 30.0)]
    hazards = [wits.Hazard(x=19, y=27, radius=1.5), wits.Hazard(x=41, y=27, radius=1.5)]
    assert judge(terrain, route, hazards)[0] is False
    fix = wits.repair_route(terrain, ROVER, route, hazards, keep_waypoints=True)
    assert fix.ok, fix.message
    assert via in fix.waypoints and fix.waypoints[0] == route[0] and fix.waypoints[-1] == route[-1]
    assert judge(terrain, fix.waypoints, hazards) == (True, True, True)
    k = fix.waypoints.index(via)
    before = sum(math.dist(a, b) for a, b in zip(fix.waypoints[:k + 1], fix.waypoints[1:k + 1]))
    assert math.dist(route[0], via) <= before <= 1.5 * math.dist(route[0], via)
    # Without keeping it, the repair need not go there.
    free = wits.repair_route(terrain, ROVER, route, hazards)
    assert free.ok and via not in free.waypoints and free.length_m <= fix.length_m


def test_an_already_safe_straight_drive_stays_as_it_is():
    fix = wits.repair_route(FLAT, ROVER, [(5, 5), (35, 35)], [wits.Hazard(x=30, y=5, radius=1.0)])
    assert fix.ok and fix.waypoints == [(5.0, 5.0), (35.0, 35.0)]
    assert fix.length_m == pytest.approx(math.hypot(30, 30))


def test_the_plan_settings_are_the_ones_checked():
    # A wider safe distance asks for a wider berth: the repair honours the numbers it was given.
    boulder = [wits.Hazard(x=20, y=20, radius=1.0)]
    fix = wits.repair_route(FLAT, "m2020", [(8, 20), (32, 20)], boulder, step=0.1, safe_distance=2.5,
                            collision_distance=0.5, mode="exact")
    assert fix.ok
    assert judge(FLAT, fix.waypoints, boulder, step=0.1, safe_distance=2.5, collision_distance=0.5,
                 mode="exact") == (True, True, True)
    assert fix.result.summary["samples"] == wits.simulate(FLAT, "m2020", fix.waypoints, boulder,
                                                          step=0.1).summary["samples"]


@pytest.mark.parametrize("kwargs, field", [
    ({"waypoints": [(5, 5)]}, "waypoints"),
    ({"grid_m": -0.5}, "grid_m"),
    ({"safe_distance": 0.2}, "safe_distance"),
    ({"mode": "fast"}, "mode"),
    ({"step": 0}, "step"),
    ({"hazards": [{"x": 1, "y": 2, "radius": -1}]}, "hazards[0].radius"),
])
def test_bad_input_names_its_field(kwargs, field):
    args = {"waypoints": [(5, 5), (30, 30)], **kwargs}
    with pytest.raises(wits.InputError) as err:
        wits.repair_route(FLAT, ROVER, **args)
    assert err.value.field == field


def test_progress_moves_forward_and_what_it_raises_stops_the_repair():
    boulder = [wits.Hazard(x=20, y=20, radius=2.0)]
    seen = []
    fix = wits.repair_route(FLAT, ROVER, [(10, 20), (30, 20)], boulder, step=0.05, progress=seen.append)
    assert fix.ok and seen == sorted(seen) and seen[0] == 0.05 and seen[-1] == 0.9, seen
    assert any(0.05 < f < 0.85 for f in seen), seen  # inside the leg: its cost map

    class Enough(Exception):
        pass

    def stop(fraction):
        if fraction > 0.05:
            raise Enough()

    with pytest.raises(Enough):
        wits.repair_route(FLAT, ROVER, [(10, 20), (30, 20)], boulder, step=0.05, progress=stop)
