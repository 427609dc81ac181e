import { describe, expect, it } from "vitest";
import type { Heights, Simulation } from "../src/api/client";
import { behindRover, type Built, DrapeThrottle, drapeHeight, FrameRequests, heightsArrived, isClick, isReady,
  rebuildFor } from "../src/views/scene3d/changes";

const sim = {} as Simulation;
const built = (): Built => ({ simulation: sim, hazards: [] });

describe("rebuildFor", () => {
  it("builds both overlays the first time", () => {
    expect(rebuildFor(null, built(), false)).toEqual({ path: true, hazards: true });
  });
  it("rebuilds nothing when neither the simulation nor the hazards were replaced", () => {
    const b = built();
    expect(rebuildFor(b, { ...b }, false)).toEqual({ path: false, hazards: false });
  });
  it("a new simulation rebuilds the path only; new hazards the hazards only", () => {
    const b = built();
    expect(rebuildFor(b, { ...b, simulation: {} as Simulation }, false)).toEqual({ path: true, hazards: false });
    expect(rebuildFor(b, { ...b, hazards: [] }, false)).toEqual({ path: false, hazards: true });
  });
  it("a new ground re-drapes both", () => {
    const b = built();
    expect(rebuildFor(b, b, true)).toEqual({ path: true, hazards: true });
  });
});

describe("heightsArrived", () => {
  const h = {} as Heights;
  it("only for new heights, not for their absence or the same ones again", () => {
    expect(heightsArrived(null, h)).toBe(true);
    expect(heightsArrived(h, h)).toBe(false);
    expect(heightsArrived(h, null)).toBe(false);
    expect(heightsArrived(h, {} as Heights)).toBe(true);
  });
});

describe("drapeHeight", () => {
  it("with chunks: the finest surface, else the coarse one", () => {
    expect(drapeHeight(true, 5, 3)).toBe(3);
    expect(drapeHeight(true, 5, null)).toBe(5);
    expect(drapeHeight(true, null, null)).toBeNull();
  });
  it("with the two meshes: the higher of both, so that nothing is hidden under either", () => {
    expect(drapeHeight(false, 5, 3)).toBe(5);
    expect(drapeHeight(false, 2, 3)).toBe(3);
    expect(drapeHeight(false, null, 3)).toBe(3);
    expect(drapeHeight(false, 2, null)).toBe(2);
  });
});

describe("DrapeThrottle", () => {
  it("drapes at once the first time, then at most once a second, waking once for the rest", () => {
    const t = new DrapeThrottle(1000);
    expect(t.decide(1, 5000)).toBe("now");
    expect(t.decide(1, 5100)).toBeNull(); // nothing new
    expect(t.decide(2, 5300)).toBe(700); // new tiles, too soon: come back when the second is up
    expect(t.decide(3, 5400)).toBeNull(); // already waiting
    t.woke();
    expect(t.decide(3, 6000)).toBe("now");
    expect(t.decide(3, 9000)).toBeNull();
  });
});

describe("isReady", () => {
  const all = { heights: true, terrainDrawn: true, hasPath: true, roverShown: true };
  it("needs the heights, the terrain drawn and, with a path, the rover on it", () => {
    expect(isReady(all)).toBe(true);
    expect(isReady({ ...all, heights: false })).toBe(false);
    expect(isReady({ ...all, terrainDrawn: false })).toBe(false);
    expect(isReady({ ...all, roverShown: false })).toBe(false);
    expect(isReady({ ...all, hasPath: false, roverShown: false })).toBe(true);
  });
});

describe("isClick", () => {
  it("a release within 4 px (Manhattan) of the press is a click; farther, or without a press, not", () => {
    expect(isClick([10, 10], [11, 12])).toBe(true);
    expect(isClick([10, 10], [12, 12])).toBe(false);
    expect(isClick(null, [10, 10])).toBe(false);
  });
});

describe("behindRover", () => {
  it("starts the follow camera 2.2 spans behind the rover along its heading, 0.6 of that above", () => {
    const close = (got: number[], want: number[]) => want.forEach((w, i) => expect(got[i]).toBeCloseTo(w, 9));
    close(behindRover({ x: 10, y: 20, z: 1 }, 0, 2), [5.6, 20, 3.64]);
    close(behindRover({ x: 0, y: 0, z: 0 }, Math.PI / 2, 1), [0, -2.2, 1.32]);
  });
});

describe("FrameRequests", () => {
  it("draws one frame for any number of requests before the display refresh, and none once stopped", () => {
    const pending: (() => void)[] = [];
    let draws = 0;
    const frames = new FrameRequests(() => draws++, (cb) => pending.push(cb));
    frames.request();
    frames.request();
    expect(pending.length).toBe(1);
    pending.shift()!();
    expect(draws).toBe(1);
    frames.request(); // a request after the frame asks for the next one
    frames.stop();
    pending.shift()!();
    frames.request();
    expect([draws, pending.length]).toEqual([1, 0]);
  });
});
