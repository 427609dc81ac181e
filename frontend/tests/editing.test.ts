import { describe, expect, it } from "vitest";
import type { Hazard, Suggestion } from "../src/api/client";
import type { Point } from "../src/state/geometry";
import { type Mode, type PlanView, Store } from "../src/state/store";
import { EditSession, type EditingOutputs } from "../src/views/overhead/editing";

const A = { x: 0, y: 0 }, B = { x: 10, y: 0 }, C = { x: 10, y: 10 };
const hazard = (id: number, x: number, y: number, radius: number): Hazard =>
  ({ id, x, y, z: null, radius, comment: `h${id}`, source: "manual", version: 4 }) as unknown as Hazard;

/** A session over a store showing the route A B C (version 5) and hazard 1, and what it sent out. */
function session(mode: Mode = "pan", waypoints: Point[] = [A, B, C]) {
  const store = new Store();
  const view: Partial<PlanView> = { mode, waypoints, waypointsVersion: 5, hazards: [hazard(1, 5, 5, 1)], editing: null };
  store.set({ view: view as PlanView });
  const sent: [string, unknown][] = [];
  const out: EditingOutputs = {
    preview: (d) => sent.push(["preview", d]), stopPreview: () => sent.push(["stop", null]),
    report: (c) => sent.push(["report", c]), saveWaypoints: (e, v) => sent.push(["saveWaypoints", { ...e, version: v }]),
    append: (p) => sent.push(["append", p]), saveHazard: (e) => sent.push(["saveHazard", e]),
  };
  return { store, sent, edit: new EditSession(store, out), view: () => store.get().view! };
}

describe("a click", () => {
  it("in Add hazard mode opens a new hazard's window there, saving nothing", () => {
    const s = session("hazard");
    s.edit.clickAt({ x: 3, y: 4 });
    expect(s.view().editing).toEqual({ hazard: null, x: 3, y: 4 });
    expect(s.sent).toEqual([]);
  });
  it("in Add waypoints mode appends one (the command shows it; the store is not touched first)", () => {
    const s = session("waypoint");
    s.edit.clickAt({ x: 3, y: 4 });
    expect(s.sent).toEqual([["append", { x: 3, y: 4 }]]);
    expect(s.view().waypoints).toEqual([A, B, C]);
  });
  it("on a hazard or a suggestion opens its window; on nothing, none", () => {
    const s = session();
    s.edit.select(undefined, undefined);
    expect(s.view().editing).toBeNull();
    const suggestion = { x: 7, y: 8, z: null, radius: 1, comment: "rock" } as Suggestion;
    s.edit.select(undefined, suggestion);
    expect(s.view().editing).toEqual({ hazard: null, x: 7, y: 8, suggestion });
  });
});

describe("the keyboard's click", () => {
  it("Enter or Space acts at the map's centre in the editing modes", () => {
    const s = session("hazard");
    expect(s.edit.key("Enter", { x: 1, y: 2 })).toBe(true);
    expect(s.view().editing).toEqual({ hazard: null, x: 1, y: 2 });
    const w = session("waypoint");
    expect(w.edit.key(" ", { x: 1, y: 2 })).toBe(true);
    expect(w.sent).toEqual([["append", { x: 1, y: 2 }]]);
  });
  it("does nothing in pan mode, with a window open, without a centre, or for another key", () => {
    expect(session("pan").edit.key("Enter", A)).toBe(false);
    const open = session("hazard");
    open.edit.clickAt(A);
    expect(open.edit.key("Enter", B)).toBe(false);
    expect(open.view().editing).toMatchObject({ x: 0, y: 0 });
    expect(session("hazard").edit.key("Enter", null)).toBe(false);
    expect(session("hazard").edit.key("a", A)).toBe(false);
  });
});

describe("dragging a waypoint", () => {
  it("shows the draft, previews it and tells colleagues; the drop saves once, based on the version it began from", () => {
    const s = session();
    s.edit.waypointStart(1);
    s.store.view({ waypointsVersion: 6 }); // a colleague's change arrives during the drag
    s.edit.waypointMove({ x: 12, y: 1 });
    const moved = [A, { x: 12, y: 1 }, C];
    expect(s.view().waypoints).toEqual(moved);
    expect(s.sent).toEqual([
      ["report", { dragging: { kind: "waypoint", id: 0, waypoints: [[0, 0], [12, 1], [10, 10]] } }],
      ["preview", { waypoints: moved, hazards: [{ x: 5, y: 5, z: null, radius: 1, comment: "h1", source: "manual" }] }],
    ]);
    s.sent.length = 0;
    s.edit.waypointEnd({ x: 12, y: 2 });
    expect(s.sent).toEqual([["stop", null], ["report", { dragging: null }],
      ["saveWaypoints", { before: [A, B, C], after: [A, { x: 12, y: 2 }, C], version: 5 }]]);
  });
  it("dropped where it was, saves nothing but still ends the preview and the presence drag", () => {
    const s = session();
    s.edit.waypointStart(2);
    s.edit.waypointEnd(C);
    expect(s.sent).toEqual([["stop", null], ["report", { dragging: null }]]);
  });
});

describe("editing the polyline", () => {
  it("ignores the store's own redraws of it; an insertion between start and end is saved", () => {
    const s = session("waypoint");
    s.edit.routeMove([A, C]); // redrawn from the store: not the user's
    expect(s.sent).toEqual([]);
    s.edit.routeStart();
    const inserted = [A, { x: 5, y: 0 }, B, C];
    s.edit.routeMove(inserted);
    expect(s.view().waypoints).toEqual(inserted);
    s.edit.routeEnd(inserted);
    expect(s.sent.at(-1)).toEqual(["saveWaypoints", { before: [A, B, C], after: inserted, version: 5 }]);
  });
});

describe("dragging a hazard's rim", () => {
  it("shows the new radius, previews it, says which hazard is dragged, and saves the edit at the drop", () => {
    const s = session();
    const h = s.view().hazards[0];
    s.edit.rimStart(h);
    s.edit.rimMove(1, { x: 5, y: 5, radius: 3 });
    expect(s.view().hazards[0]).toMatchObject({ id: 1, radius: 3 });
    expect(s.sent[0]).toEqual(["report", { dragging: { kind: "hazard", id: 1, waypoints: null } }]);
    expect(s.sent[1]).toEqual(["preview", { waypoints: [A, B, C],
      hazards: [{ x: 5, y: 5, z: null, radius: 3, comment: "h1", source: "manual" }] }]);
    s.edit.rimEnd({ x: 5, y: 5, radius: 3 });
    expect(s.sent.at(-1)).toEqual(["saveHazard", { id: 1, version: 4,
      before: { x: 5, y: 5, z: null, radius: 1, comment: "h1", source: "manual" },
      after: { x: 5, y: 5, z: null, radius: 3, comment: "h1", source: "manual" } }]);
  });
  it("a change of the circle without a drag (the store redrawing it) does nothing", () => {
    const s = session();
    s.edit.rimMove(1, { x: 5, y: 5, radius: 3 });
    expect(s.sent).toEqual([]);
    expect(s.view().hazards[0].radius).toBe(1);
  });
});
