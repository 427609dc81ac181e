import * as THREE from "three";
import { describe, expect, it } from "vitest";
import type { RoverGeometry } from "../src/api/client";
import type { Pose } from "../src/state/samples";
import { RoverModel } from "../src/views/scene3d/rover";
import m2020json from "./fixtures/m2020.json";

// The real m2020 preset (wits.rovers.get("m2020").model_dump()). In the body frame (x forward,
// y left, z up; origin = midpoint of the rocker pivots) its left axles are
//   front (0.881, 1.0625, -0.63038) on the rocker, middle (-0.30402, 1.1845, -0.63038) and
//   rear (-1.379, 1.0625, -0.63038) on the bogie ("middle_rear"), bogie pivot (x -0.754, z -0.23).
// Every expected position below is computed here from those numbers and docs/design.md §3, by rotations
// written out by hand, never by asking the model.
const G = m2020json as RoverGeometry;

type V3 = [number, number, number];
const WHEELS = ["left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear"] as const;
type Wheel = (typeof WHEELS)[number];
const DEG = Math.PI / 180;

/** A pose with everything zero (level, heading north, at the world origin) except ``patch``. */
function pose(patch: Partial<Pose> = {}): Pose {
  return {
    s: 0, x: 0, y: 0, z: 0, heading: 0, pitch: 0, roll: 0, tilt: 0, rockerLeft: 0, rockerRight: 0,
    bogieLeft: 0, bogieRight: 0, clearance: null, margin: null, flags: [], ...patch,
  };
}

/** Nominal body-frame axle centre of each wheel (docs/design.md §4: the right side mirrors y). */
function nominal(g: RoverGeometry): Record<Wheel, V3> {
  const { front: f, middle: m, rear: r } = g.wheels;
  return {
    left_front: [f.x, f.y, f.z], left_middle: [m.x, m.y, m.z], left_rear: [r.x, r.y, r.z],
    right_front: [f.x, -f.y, f.z], right_middle: [m.x, -m.y, m.z], right_rear: [r.x, -r.y, r.z],
  };
}

/**
 * Turn ``p`` about an axis parallel to body y through (px, pz) by ``deg``, the sense in which
 * "> 0" lifts the forward end (docs/design.md §3 for pitch, rocker and bogie): a point ahead of the
 * pivot (dx > 0) goes up by dx·sin.
 */
function liftForward([x, y, z]: V3, px: number, pz: number, deg: number): V3 {
  const c = Math.cos(deg * DEG), s = Math.sin(deg * DEG);
  const dx = x - px, dz = z - pz;
  return [px + dx * c - dz * s, y, pz + dx * s + dz * c];
}

/** Roll about body x by ``deg``; > 0 puts the right side (y < 0) down: z gains y·sin. */
function roll([x, y, z]: V3, deg: number): V3 {
  const c = Math.cos(deg * DEG), s = Math.sin(deg * DEG);
  return [x, y * c - z * s, y * s + z * c];
}

/** A wheel's body-frame axle centre with the joints of ``p`` applied (m2020: bogie carries middle and rear). */
function articulated(g: RoverGeometry, wheel: Wheel, p: Pose): V3 {
  const left = wheel.startsWith("left");
  const rocker = left ? p.rockerLeft : p.rockerRight, bogie = left ? p.bogieLeft : p.bogieRight;
  let q = nominal(g)[wheel];
  // The bogie turns about its pivot on the rocker first, then the rocker (carrying the bogie)
  // about its pivot, which lies on the body's y axis (x = z = 0, docs/design.md §4).
  if (!wheel.endsWith("front")) q = liftForward(q, g.bogie_pivot.x, g.bogie_pivot.z, bogie);
  return liftForward(q, 0, 0, rocker);
}

/**
 * World position (relative to ``origin``) of a body-frame point: roll, then pitch, then heading,
 * i.e. R = Rz(90° − heading)·Ry(−pitch)·Rx(roll) as in the backend's rotation (kernels.rotation_sc).
 * Heading is clockwise from north, so body x points along (sin h, cos h) and body y (left) along
 * (−cos h, sin h).
 */
function toWorld(b: V3, p: Pose, origin: V3 = [0, 0, 0]): V3 {
  const [x, y, z] = liftForward(roll(b, p.roll), 0, 0, p.pitch);
  const sh = Math.sin(p.heading * DEG), ch = Math.cos(p.heading * DEG);
  return [p.x - origin[0] + x * sh - y * ch, p.y - origin[1] + x * ch + y * sh, p.z - origin[2] + z];
}

/**
 * The model's six wheel meshes by name. The side comes from the rocker a wheel hangs on, and
 * front/middle/rear from its x in the rover's own frame (largest x = front), so the labels do not
 * depend on any of the positions the tests then check.
 */
function wheelMeshes(model: RoverModel): Record<Wheel, THREE.Object3D> {
  model.setPose(pose({ heading: 90 }), new THREE.Vector3());
  model.root.updateMatrixWorld(true);
  const meshes: THREE.Object3D[] = [];
  model.root.traverse((o) => o.name === "wheel" && meshes.push(o));
  expect(meshes).toHaveLength(6);
  const sideOf = (o: THREE.Object3D): string => {
    for (let a: THREE.Object3D | null = o; a; a = a.parent) if (a.name.startsWith("rocker_")) return a.name.slice(7);
    throw new Error("a wheel outside both rockers");
  };
  const localX = (o: THREE.Object3D) => model.root.worldToLocal(o.getWorldPosition(new THREE.Vector3())).x;
  const out = {} as Record<Wheel, THREE.Object3D>;
  for (const side of ["left", "right"]) {
    const three = meshes.filter((o) => sideOf(o) === side).sort((a, b) => localX(b) - localX(a));
    expect(three, side).toHaveLength(3);
    out[`${side}_front` as Wheel] = three[0];
    out[`${side}_middle` as Wheel] = three[1];
    out[`${side}_rear` as Wheel] = three[2];
  }
  return out;
}

/** Pose the model and read back every wheel's world position. */
function place(p: Pose, origin: V3 = [0, 0, 0]): Record<Wheel, V3> {
  const model = new RoverModel(G);
  const meshes = wheelMeshes(model);
  model.setPose(p, new THREE.Vector3(...origin));
  model.root.updateMatrixWorld(true);
  const out = {} as Record<Wheel, V3>;
  for (const w of WHEELS) out[w] = meshes[w].getWorldPosition(new THREE.Vector3()).toArray();
  return out;
}

/** Every wheel where the hand computation puts it, to 1e-9 m; the message names the wheel. */
function expectWheelsAt(actual: Record<Wheel, V3>, expected: Record<Wheel, V3>): void {
  for (const w of WHEELS)
    for (let k = 0; k < 3; k++) expect(actual[w][k], `${w} ${"xyz"[k]}`).toBeCloseTo(expected[w][k], 9);
}

const map = (f: (w: Wheel) => V3) => Object.fromEntries(WHEELS.map((w) => [w, f(w)])) as Record<Wheel, V3>;

describe("RoverModel", () => {
  it("has six wheels and a span from the front to the rear wheel's edge", () => {
    const model = new RoverModel(G);
    const names: string[] = [];
    model.root.traverse((o) => names.push(o.name));
    expect(names.filter((n) => n === "wheel")).toHaveLength(6);
    expect(model.span).toBeCloseTo(0.881 + 1.379 + 2 * 0.2625, 12);
  });

  it("is hidden until posed, and hidden again by setPose(null) (no pose from the solver)", () => {
    const model = new RoverModel(G);
    expect(model.root.visible).toBe(false);
    model.setPose(pose(), new THREE.Vector3());
    expect(model.root.visible).toBe(true);
    model.setPose(null, new THREE.Vector3());
    expect(model.root.visible).toBe(false);
  });

  it("heading 90 (east): body x is world +x, body y is world +y, so world = position + axle", () => {
    const [x, y, z] = [12, -7, 3.5];
    const n = nominal(G);
    expectWheelsAt(place(pose({ x, y, z, heading: 90 })),
      map((w) => [x + n[w][0], y + n[w][1], z + n[w][2]]));
  });

  it("heading 0 (north): body x is world +y and body y (left) is world −x", () => {
    const [x, y, z] = [12, -7, 3.5];
    const n = nominal(G);
    const out = place(pose({ x, y, z, heading: 0 }));
    expectWheelsAt(out, map((w) => [x - n[w][1], y + n[w][0], z + n[w][2]]));
    expect(out.left_front[0]).toBeLessThan(x); // the left wheels are west of a rover facing north
  });

  it("heading 180 (south): body x is world −y and body y (left) is world +x", () => {
    const n = nominal(G);
    expectWheelsAt(place(pose({ heading: 180 })), map((w) => [n[w][1], -n[w][0], n[w][2]]));
  });

  it("heading 45 turns clockwise from north: the front wheels go north-east", () => {
    const out = place(pose({ heading: 45 }));
    const f = G.wheels.front, r2 = Math.SQRT1_2;
    // forward = (sin 45, cos 45), left = (−cos 45, sin 45)
    expect(out.left_front[0]).toBeCloseTo(f.x * r2 - f.y * r2, 9);
    expect(out.left_front[1]).toBeCloseTo(f.x * r2 + f.y * r2, 9);
    expect(out.right_front[0]).toBeCloseTo(f.x * r2 + f.y * r2, 9);
  });

  it("draws the rover relative to the scene origin", () => {
    const n = nominal(G);
    const out = place(pose({ x: 1000, y: 2000, z: 50, heading: 90 }), [990, 1990, 40]);
    expectWheelsAt(out, map((w) => [10 + n[w][0], 10 + n[w][1], 10 + n[w][2]]));
  });

  it("pitch > 0 (nose up) raises the front wheels and lowers the rear ones", () => {
    const p = pose({ heading: 90, pitch: 10 });
    const out = place(p);
    // Hand check of the left front and rear about the body origin:
    // z = x·sin 10° + z0·cos 10° = 0.881·0.17365 − 0.63038·0.98481 = −0.46782 (up from −0.63038);
    // rear: −1.379·0.17365 − 0.63038·0.98481 = −0.86026 (down).
    expect(out.left_front[2]).toBeCloseTo(-0.46781906681927, 9);
    expect(out.left_front[0]).toBeCloseTo(0.9770799686414348, 9);
    expect(out.left_rear[2]).toBeCloseTo(-0.8602639483465325, 9);
    expect(out.left_rear[0]).toBeCloseTo(-1.2485855531661554, 9);
    expect(out.right_front[2]).toBeGreaterThan(G.wheels.front.z);
    expect(out.right_rear[2]).toBeLessThan(G.wheels.rear.z);
    expectWheelsAt(out, map((w) => toWorld(nominal(G)[w], p)));
  });

  it("roll > 0 puts the right side (body y < 0) down and the left side up", () => {
    const p = pose({ heading: 90, roll: 8 });
    const out = place(p);
    for (const pos of ["front", "middle", "rear"] as const) {
      const a = G.wheels[pos];
      const s = Math.sin(8 * DEG), c = Math.cos(8 * DEG);
      expect(out[`left_${pos}`][2], pos).toBeCloseTo(a.y * s + a.z * c, 9); // up
      expect(out[`right_${pos}`][2], pos).toBeCloseTo(-a.y * s + a.z * c, 9); // down
      expect(out[`right_${pos}`][2]).toBeLessThan(out[`left_${pos}`][2]);
    }
    expectWheelsAt(out, map((w) => toWorld(nominal(G)[w], p)));
  });

  it("rocker_left > 0 raises the left front wheel (on the rocker) and lowers the left middle and rear (on the bogie)", () => {
    const p = pose({ heading: 90, rockerLeft: 5 });
    const out = place(p);
    const n = nominal(G);
    expect(out.left_front[2]).toBeGreaterThan(n.left_front[2]);
    expect(out.left_middle[2]).toBeLessThan(n.left_middle[2]);
    expect(out.left_rear[2]).toBeLessThan(n.left_rear[2]);
    // The whole left linkage turns about the rocker pivot (body x = z = 0): front (0.881, −0.63038)
    // goes to z = 0.881·sin 5° − 0.63038·cos 5°.
    const s = Math.sin(5 * DEG), c = Math.cos(5 * DEG);
    expect(out.left_front[2]).toBeCloseTo(0.881 * s - 0.63038 * c, 5);
    expect(out.left_rear[2]).toBeCloseTo(-1.379 * s - 0.63038 * c, 5);
    // The right side does not move (the model takes both rocker angles as given).
    for (const w of ["right_front", "right_middle", "right_rear"] as const)
      for (let k = 0; k < 3; k++) expect(out[w][k], w).toBeCloseTo(n[w][k], 9);
    expectWheelsAt(out, map((w) => toWorld(articulated(G, w, p), p)));
  });

  it("rocker_right > 0 does the same on the right side", () => {
    const p = pose({ heading: 90, rockerRight: 5 });
    const out = place(p);
    const n = nominal(G);
    expect(out.right_front[2]).toBeGreaterThan(n.right_front[2]);
    expect(out.right_rear[2]).toBeLessThan(n.right_rear[2]);
    expectWheelsAt(out, map((w) => toWorld(articulated(G, w, p), p)));
  });

  it("bogie_left > 0 raises the left middle wheel relative to the left rear, about the bogie pivot", () => {
    const p = pose({ heading: 90, bogieLeft: 12 });
    const out = place(p);
    const n = nominal(G);
    expect(out.left_middle[2]).toBeGreaterThan(n.left_middle[2]);
    expect(out.left_rear[2]).toBeLessThan(n.left_rear[2]);
    // Middle is 0.44998 m ahead of the pivot (x −0.754) and 0.40038 m below it (z −0.23).
    const s = Math.sin(12 * DEG), c = Math.cos(12 * DEG);
    expect(out.left_middle[2]).toBeCloseTo(-0.23 + 0.44998 * s - 0.40038 * c, 5);
    expect(out.left_rear[2]).toBeCloseTo(-0.23 - 0.625 * s - 0.40038 * c, 5);
    // The front wheel hangs on the rocker and stays put; so does the whole right side.
    for (const w of ["left_front", "right_front", "right_middle", "right_rear"] as const)
      for (let k = 0; k < 3; k++) expect(out[w][k], w).toBeCloseTo(n[w][k], 9);
    expectWheelsAt(out, map((w) => toWorld(articulated(G, w, p), p)));
  });

  it("bogie_right > 0 raises the right middle wheel relative to the right rear", () => {
    const p = pose({ heading: 90, bogieRight: 12 });
    const out = place(p);
    expect(out.right_middle[2]).toBeGreaterThan(G.wheels.middle.z);
    expect(out.right_rear[2]).toBeLessThan(G.wheels.rear.z);
    expectWheelsAt(out, map((w) => toWorld(articulated(G, w, p), p)));
  });

  it("composes everything as the backend does: joints, then roll, pitch and heading", () => {
    const p = pose({ x: 310, y: -42, z: 12, heading: 33, pitch: 6, roll: -4, rockerLeft: 3, rockerRight: -3,
      bogieLeft: 9, bogieRight: -7 });
    const origin: V3 = [300, -50, 10];
    expectWheelsAt(place(p, origin), map((w) => toWorld(articulated(G, w, p), p, origin)));
  });
});
