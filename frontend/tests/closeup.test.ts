import { describe, expect, it } from "vitest";
import type { RoverGeometry } from "../src/api/client";
import type { Pose } from "../src/state/samples";
import { backView, groundAt, sideView } from "../src/views/closeup/linkage";
import m2020json from "./fixtures/m2020.json";

const m2020 = m2020json as unknown as RoverGeometry;
const level: Pose = { s: 0, x: 0, y: 0, z: 0, heading: 0, pitch: 0, roll: 0, tilt: 0, rockerLeft: 0, rockerRight: 0,
  bogieLeft: 0, bogieRight: 0, clearance: 0.4, margin: null, flags: [] };

describe("the close-up's linkage", () => {
  it("puts the axles at their nominal places on level ground", () => {
    const side = sideView(m2020, level);
    const w = m2020.wheels;
    const expected = [[w.front.x, w.front.z], [w.middle.x, w.middle.z], [w.rear.x, w.rear.z]];
    side.wheels.forEach(([x, z], i) => { expect(x).toBeCloseTo(expected[i][0], 9); expect(z).toBeCloseTo(expected[i][1], 9); });
    expect(side.rocker[1]).toEqual([0, 0]); // the rocker turns about the body origin
  });

  it("raises the nose for a positive pitch, by the pitch angle", () => {
    const [front, , rear] = sideView(m2020, { ...level, pitch: 10 }).wheels;
    const slope = (front[1] - rear[1]) / (front[0] - rear[0]);
    const flat = (m2020.wheels.front.z - m2020.wheels.rear.z) / (m2020.wheels.front.x - m2020.wheels.rear.x);
    expect(Math.atan(slope) - Math.atan(flat)).toBeCloseTo((10 * Math.PI) / 180, 9);
  });

  it("turns the bogie on the rocker and the rocker about the origin, forward ends rising", () => {
    const bogie = sideView(m2020, { ...level, bogieLeft: 5 });
    expect(bogie.wheels[1][1]).toBeGreaterThan(m2020.wheels.middle.z); // the bogie's forward wheel rises
    expect(bogie.wheels[0][1]).toBeCloseTo(m2020.wheels.front.z, 9); // the rocker's own wheel stays
    const rocker = sideView(m2020, { ...level, rockerLeft: 5 });
    expect(rocker.wheels[0][1]).toBeGreaterThan(m2020.wheels.front.z);
  });

  it("puts the right side down for a positive roll, seen from behind with the left on the left", () => {
    const [left, right] = backView(m2020, { ...level, roll: 8 }).wheels;
    expect(left[0]).toBeLessThan(0);
    expect(right[1]).toBeLessThan(left[1]);
  });
});

describe("the close-up's ground", () => {
  // A plane rising 0.1 m per metre to the east: z = 0.1 x, on cells of 0.5 m around the origin.
  const cols = 41, rows = 41, cell = 0.5;
  const z = new Float32Array(rows * cols);
  for (let r = 0; r < rows; r++) for (let c = 0; c < cols; c++) z[r * cols + c] = 0.1 * (-10 + (c + 0.5) * cell);
  const plane = { z, rows, cols, cell: [cell, cell] as [number, number], origin: [-10, 10] as [number, number] };

  it("lies higher on the rover's left when the ground rises to its left (heading south: left is east)", () => {
    const pose = { ...level, heading: 180 };
    expect(groundAt(plane, pose, 0, 1)).toBeCloseTo(0.1, 5);
    expect(groundAt(plane, pose, 0, -1)).toBeCloseTo(-0.1, 5);
    expect(groundAt(plane, pose, 2, 0)).toBeCloseTo(0, 5); // along the heading the plane is level
  });

  it("lies lower on the left when the rover faces north (left is west) and rises ahead when it faces east", () => {
    expect(groundAt(plane, level, 0, 1)).toBeCloseTo(-0.1, 5);
    expect(groundAt(plane, { ...level, heading: 90 }, 2, 0)).toBeCloseTo(0.2, 5);
    expect(groundAt(plane, { ...level, heading: 90 }, 0, 3)).toBeCloseTo(0, 5);
  });

  it("is measured from the pose's own height", () => {
    expect(groundAt(plane, { ...level, x: 4, z: 0.4, heading: 0 }, 0, 0)).toBeCloseTo(0, 5);
    expect(groundAt(plane, { ...level, x: 100 }, 0, 0)).toBeNull(); // off the terrain
  });
});
