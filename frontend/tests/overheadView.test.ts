import { describe, expect, it } from "vitest";
import type { Simulation } from "../src/api/client";
import { type Drawn, drawnOf, hasItsData, redrawFor } from "../src/views/overhead/redraw";
import { centreAfterSeek, FitUntilMoved } from "../src/views/overhead/viewport";

const sim = {} as Simulation;
const base = (): Drawn => ({ hazards: [], suggestions: [], proposal: null, simulation: null, waypoints: [] });

describe("redrawFor", () => {
  it("draws everything the first time", () => {
    expect(redrawFor(null, base())).toEqual({ hazards: true, suggestions: true, proposal: true, path: true,
      waypoints: true, recolour: true });
  });
  it("redraws nothing when nothing was replaced", () => {
    const view = base();
    expect(Object.values(redrawFor(drawnOf(view), { ...view })).some(Boolean)).toBe(false);
  });
  it("a waypoint drag redraws the path and the waypoints, not the hazards, and closes no recolour measure", () => {
    const view = base();
    const r = redrawFor(drawnOf(view), { ...view, waypoints: [{ x: 1, y: 1 }] });
    expect(r).toEqual({ hazards: false, suggestions: false, proposal: false, path: true, waypoints: true, recolour: false });
  });
  it("a new simulation recolours the path and the turn rings", () => {
    const view = base();
    const r = redrawFor(drawnOf(view), { ...view, simulation: sim });
    expect([r.path, r.waypoints, r.recolour, r.hazards]).toEqual([true, true, true, false]);
  });
  it("a rim drag redraws only the hazards", () => {
    const view = base();
    expect(redrawFor(drawnOf(view), { ...view, hazards: [] })).toMatchObject({ hazards: true, path: false, waypoints: false });
  });
  it("the view has its data once simulated, or when there is no path to simulate", () => {
    expect(hasItsData({ simulation: null, waypoints: [{ x: 0, y: 0 }] })).toBe(true);
    expect(hasItsData({ simulation: null, waypoints: [{ x: 0, y: 0 }, { x: 1, y: 1 }] })).toBe(false);
    expect(hasItsData({ simulation: sim, waypoints: [{ x: 0, y: 0 }, { x: 1, y: 1 }] })).toBe(true);
  });
});

describe("FitUntilMoved", () => {
  it("fits until the user moves the view, and its own fitting is not a user's move", () => {
    const policy = new FitUntilMoved();
    let fits = 0;
    const fit = () => { fits++; policy.moved(); }; // fitting moves the view too
    policy.fit(fit);
    policy.fit(fit);
    expect([fits, policy.movedByUser]).toEqual([2, false]);
    policy.moved(); // a pan
    policy.fit(fit);
    expect([fits, policy.movedByUser]).toEqual([2, true]);
  });
});

describe("centreAfterSeek", () => {
  const extent = [0, 0, 100, 50];
  it("leaves a place in sight where it is, edges included", () => {
    expect(centreAfterSeek(extent, [50, 25])).toBeNull();
    expect(centreAfterSeek(extent, [100, 50])).toBeNull();
  });
  it("brings a place out of sight to the centre", () => {
    expect(centreAfterSeek(extent, [150, 25])).toEqual([150, 25]);
  });
  it("does nothing where the path has no point", () => {
    expect(centreAfterSeek(extent, null)).toBeNull();
  });
});
