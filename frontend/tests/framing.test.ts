import * as THREE from "three";
import { describe, expect, it } from "vitest";
import { framing, grown, ribbonWidth, routeBox } from "../src/views/scene3d/framing";
import { insetSide, startsFolded } from "../src/views/closeup/placement";

const camera = (aspect: number) => { const c = new THREE.PerspectiveCamera(50, aspect, 0.05, 1e5); c.up.set(0, 0, 1); return c; };
const ndc = (c: THREE.PerspectiveCamera, x: number, y: number, z = 0) => new THREE.Vector3(x, y, z).project(c);

describe("framing", () => {
  it("frames a 200 m route on a 16 km terrain at the route, every corner of its box in the frame", () => {
    const c = camera(1.5);
    const box = { x0: -80, y0: -15, x1: 80, y1: 15, z0: 40, z1: 48 };
    const { target } = framing(c, 16384, 120, box);
    expect(target.x).toBeCloseTo(0);
    for (const [x, y] of [[-80, -15], [80, -15], [-80, 15], [80, 15]]) {
      const p = ndc(c, x, y, 44);
      expect(Math.abs(p.x)).toBeLessThan(0.9);
      expect(p.y).toBeLessThan(0.8);
      expect(p.y).toBeGreaterThan(-0.93);
    }
    // Close to the route, not the terrain: its 160 m span takes most of the frame's width.
    const span = ndc(c, 80, 0, 44).x - ndc(c, -80, 0, 44).x;
    expect(span).toBeGreaterThan(1.4);
  });
  it("with a route over most of a small terrain, shows no band of sky above the far edge (2560 x 1440)", () => {
    const c = camera(2.05); // the 3D view's canvas at 2560 x 1440
    const box = { x0: -90, y0: -85, x1: 85, y1: 80, z0: 0, z1: 12 };
    const { target } = framing(c, 200, 10, box);
    const farEdge = Math.max(...[-100, 0, 100].map((x) => ndc(c, x, 100, 10).y));
    expect(farEdge).toBeGreaterThanOrEqual(0.96); // the far edge at (or above) the top of the frame
    expect(target.y).toBeLessThan(0); // looking a little further south
    for (const [x, y] of [[-90, -85], [85, -85]]) expect(ndc(c, x, y, 0).y).toBeGreaterThanOrEqual(-0.93); // the start in view
    // ...and no empty band below the terrain: close enough that its near edge is at the bottom of the
    // frame (it was at -0.30, a third of the view black below it).
    expect(ndc(c, 0, -100, 0).y).toBeLessThan(-0.9);
  });
  it("frames a short route with its surroundings (at least 24 m a side)", () => {
    expect(grown({ x0: 0, y0: 0, x1: 2, y1: 1 })).toEqual({ x0: -11, y0: -11.5, x1: 13, y1: 12.5 });
  });
  it("without a route frames the whole terrain with its far edge at the top of the frame", () => {
    const c = camera(1.5);
    framing(c, 100, 5, null);
    expect(ndc(c, 0, 50, 5).y).toBeGreaterThan(0.9);
    expect(ndc(c, 0, 50, 5).y).toBeLessThanOrEqual(0.97);
  });
  it("reads the route's box in the shifted world; none for one waypoint", () => {
    const origin = { x: 20, y: 10, z: 100 };
    expect(routeBox([{ x: 10, y: 20 }, { x: 30, y: 5 }], origin)).toEqual({ x0: -10, y0: -5, x1: 10, y1: 10 });
    expect(routeBox([{ x: 10, y: 20 }, { x: 30, y: 5 }], origin, (x) => 100 + x))
      .toEqual({ x0: -10, y0: -5, x1: 10, y1: 10, z0: 10, z1: 32 });
    expect(routeBox([{ x: 10, y: 20 }], origin)).toBeNull();
  });
  it("draws the ribbon as wide as the rover's swath", () => {
    expect(ribbonWidth({ wheels: { middle: { y: 1.184 } }, wheel_width: 0.4 })).toBeCloseTo(2.768);
  });
});

describe("the close-up's corner", () => {
  const view = { left: 0, right: 400 };
  const box = { left: 8, top: 150, right: 190, bottom: 292 };
  it("stays at the left while the rover is elsewhere", () => {
    expect(insetSide("left", box, view, { x: 300, y: 200 })).toBe("left");
    expect(insetSide("left", box, view, null)).toBe("left");
  });
  it("moves to the right when the rover comes under it (or within 12 px of it), and stays there", () => {
    expect(insetSide("left", box, view, { x: 100, y: 200 })).toBe("right");
    expect(insetSide("left", box, view, { x: 195, y: 140 })).toBe("right");
    const right = { left: 210, top: 150, right: 392, bottom: 292 };
    expect(insetSide("right", right, view, { x: 100, y: 200 })).toBe("right");
    expect(insetSide("right", right, view, { x: 300, y: 200 })).toBe("left");
  });
  it("starts folded in a low 3D view", () => {
    expect(startsFolded(300)).toBe(true);
    expect(startsFolded(430)).toBe(false);
  });
});
