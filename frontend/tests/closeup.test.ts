import { describe, expect, it } from "vitest";
import type { RoverGeometry } from "../src/api/client";
import type { Pose } from "../src/state/samples";
import { backView, sideView } from "../src/views/closeup/linkage";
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
