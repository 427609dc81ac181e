import { describe, expect, it } from "vitest";
import type { Hazard, Suggestion } from "../src/api/client";
import type { Mode } from "../src/state/store";
import { clickAction, isActive, RimDrag, RouteEdit, WaypointDrag, windowFor } from "../src/views/overhead/gestures";

const A = { x: 0, y: 0 }, B = { x: 10, y: 0 }, C = { x: 10, y: 10 };
const hazard = (id: number, x: number, y: number, radius: number): Hazard =>
  ({ id, x, y, z: null, radius, comment: `h${id}`, source: "manual" }) as unknown as Hazard;

describe("which gestures each mode allows", () => {
  const active = (mode: Mode) => (["click", "select", "rims", "insert", "translate"] as const).filter((g) => isActive(g, mode));
  it("pans, selects, drags rims and waypoints in pan mode", () => {
    expect(active("pan")).toEqual(["select", "rims", "translate"]);
  });
  it("only clicks for a new hazard in hazard mode (no waypoint can be dragged by mistake)", () => {
    expect(active("hazard")).toEqual(["click"]);
  });
  it("appends, inserts and drags waypoints in waypoint mode", () => {
    expect(active("waypoint")).toEqual(["click", "insert", "translate"]);
  });
});

describe("a click", () => {
  it("opens a new hazard's window in hazard mode, appends a waypoint otherwise", () => {
    expect(clickAction("hazard", { x: 1, y: 2 })).toEqual({ openHazardAt: { x: 1, y: 2 } });
    expect(clickAction("waypoint", { x: 1, y: 2 })).toEqual({ append: { x: 1, y: 2 } });
  });
  it("on a hazard or a suggestion opens its window; on nothing, none", () => {
    const h = hazard(3, 5, 6, 1);
    expect(windowFor(h, undefined)).toEqual({ hazard: h, x: 5, y: 6 });
    const s = { x: 7, y: 8, z: null, radius: 1, comment: "rock", kind: "rock", value: 0.3 } as Suggestion;
    expect(windowFor(undefined, s)).toEqual({ hazard: null, x: 7, y: 8, suggestion: s });
    expect(windowFor(undefined, undefined)).toBeNull();
  });
});

describe("WaypointDrag", () => {
  it("shows the list with the dragged waypoint moved, and saves before and after at the drop", () => {
    const drag = new WaypointDrag();
    drag.start([A, B, C], 1);
    expect(drag.move({ x: 5, y: 5 })).toEqual([A, { x: 5, y: 5 }, C]);
    expect(drag.move({ x: 6, y: 5 })).toEqual([A, { x: 6, y: 5 }, C]); // always from the list before the drag
    expect(drag.end({ x: 6, y: 5 })).toEqual({ before: [A, B, C], after: [A, { x: 6, y: 5 }, C] });
  });
  it("saves nothing when dropped where it started, or when no drag began", () => {
    const drag = new WaypointDrag();
    drag.start([A, B], 0);
    expect(drag.end({ ...A })).toBeNull();
    expect(drag.move({ x: 1, y: 1 })).toBeNull(); // over: moves are no longer a drag
    expect(drag.end({ x: 1, y: 1 })).toBeNull();
  });
});

describe("RouteEdit", () => {
  it("follows the polyline only between start and end", () => {
    const edit = new RouteEdit();
    expect(edit.move([A, B])).toBeNull(); // the store redrawing the line is not the user's change
    edit.start([A, B]);
    expect(edit.move([A, { x: 5, y: 1 }, B])).toEqual([A, { x: 5, y: 1 }, B]);
    expect(edit.end([A, { x: 5, y: 1 }, B])).toEqual({ before: [A, B], after: [A, { x: 5, y: 1 }, B] });
    expect(edit.move([A])).toBeNull();
  });
  it("saves nothing for a press that changed nothing", () => {
    const edit = new RouteEdit();
    edit.start([A, B]);
    expect(edit.end([{ ...A }, { ...B }])).toBeNull();
  });
});

describe("RimDrag", () => {
  it("shows the dragged hazard's new shape and leaves the others", () => {
    const drag = new RimDrag();
    const hazards = [hazard(1, 0, 0, 1), hazard(2, 5, 5, 2)];
    drag.start(hazards[1]);
    const shown = drag.move(hazards, { x: 5, y: 5, radius: 3 })!;
    expect(shown[0]).toBe(hazards[0]);
    expect(shown[1]).toMatchObject({ id: 2, x: 5, y: 5, radius: 3, comment: "h2" });
  });
  it("saves the edit with the hazard as it was, for undo", () => {
    const drag = new RimDrag();
    drag.start(hazard(2, 5, 5, 2));
    const edit = drag.end({ x: 6, y: 5, radius: 2 })!;
    expect(edit.id).toBe(2);
    expect(edit.before).toEqual({ x: 5, y: 5, z: null, radius: 2, comment: "h2", source: "manual" });
    expect(edit.after).toEqual({ x: 6, y: 5, z: null, radius: 2, comment: "h2", source: "manual" });
  });
  it("never makes a radius below 5 cm, even dragged through the centre", () => {
    const drag = new RimDrag();
    drag.start(hazard(2, 5, 5, 2));
    expect(drag.move([hazard(2, 5, 5, 2)], { x: 5, y: 5, radius: 0 })![0].radius).toBe(0.05);
    expect(drag.end({ x: 5, y: 5, radius: -1 })!.after.radius).toBe(0.05);
  });
  it("saves nothing when the hazard is unchanged, or without a drag", () => {
    const drag = new RimDrag();
    drag.start(hazard(2, 5, 5, 2));
    expect(drag.end({ x: 5, y: 5, radius: 2 })).toBeNull();
    expect(drag.move([hazard(2, 5, 5, 2)], { x: 1, y: 1, radius: 1 })).toBeNull();
  });
});
