import { describe, expect, it } from "vitest";
import { angleAt, type Columns, FLAG_BITS, pointAt, poseAt, sampleIndex, valueAt } from "../src/state/samples";

/** Reduce an angle to [0, 360) so that 360 and 0 (or 365 and 5) compare equal. */
const wrap = (deg: number) => ((deg % 360) + 360) % 360;

describe("sampleIndex", () => {
  const ss = [0, 1, 2.5, 4, 10];

  it("is -1 without samples", () => {
    expect(sampleIndex([], 3)).toBe(-1);
  });

  it("is 0 before the start and at the start", () => {
    expect(sampleIndex(ss, -5)).toBe(0);
    expect(sampleIndex(ss, 0)).toBe(0);
  });

  it("finds the last sample at or before s", () => {
    expect(sampleIndex(ss, 0.5)).toBe(0);
    expect(sampleIndex(ss, 1)).toBe(1); // an exact hit is that sample, not the one before
    expect(sampleIndex(ss, 2.4999)).toBe(1);
    expect(sampleIndex(ss, 2.5)).toBe(2);
    expect(sampleIndex(ss, 9.999)).toBe(3);
  });

  it("is the last index at and past the end", () => {
    expect(sampleIndex(ss, 10)).toBe(4);
    expect(sampleIndex(ss, 1e9)).toBe(4);
  });

  it("agrees with a linear scan at every sample and between them (both lengths even and odd)", () => {
    for (const n of [1, 2, 3, 8, 9]) {
      const xs = Array.from({ length: n }, (_, k) => k * 1.5);
      const scan = (s: number) => Math.max(0, xs.filter((x) => x <= s).length - 1);
      for (let s = -1; s <= n * 1.5 + 1; s += 0.25) expect(sampleIndex(xs, s), `n=${n} s=${s}`).toBe(scan(s));
    }
  });

  it("takes the last of repeated distances (a zero-length leg repeats a sample's s)", () => {
    expect(sampleIndex([0, 1, 1, 2], 1)).toBe(2);
  });

  it("works on a typed array", () => {
    expect(sampleIndex(new Float64Array([0, 2, 4]), 3)).toBe(1);
  });
});

describe("valueAt", () => {
  const columns: Columns = {
    s: [0, 2, 4, 6],
    a: [10, 20, 40, 30],
    gap: [1, null, 3, 4],
  };

  it("returns the sample values at the samples", () => {
    expect(valueAt(columns, "a", 0)).toBe(10);
    expect(valueAt(columns, "a", 2)).toBe(20);
    expect(valueAt(columns, "a", 6)).toBe(30);
  });

  it("interpolates linearly between samples", () => {
    expect(valueAt(columns, "a", 1)).toBeCloseTo(15, 12);
    expect(valueAt(columns, "a", 3.5)).toBeCloseTo(35, 12); // 20 + 0.75 × (40 − 20)
    expect(valueAt(columns, "a", 5)).toBeCloseTo(35, 12); // going down: 40 → 30
  });

  it("holds the first and last values outside the samples (no extrapolation)", () => {
    expect(valueAt(columns, "a", -3)).toBe(10);
    expect(valueAt(columns, "a", 99)).toBe(30);
  });

  it("is null where either neighbour has no value", () => {
    expect(valueAt(columns, "gap", 1)).toBeNull(); // between 1 and null
    expect(valueAt(columns, "gap", 3)).toBeNull(); // between null and 3
    expect(valueAt(columns, "gap", 2)).toBeNull(); // at the null sample itself
    expect(valueAt(columns, "gap", 5)).toBeCloseTo(3.5, 12); // both neighbours known again
  });

  it("is null for a missing column or without samples", () => {
    expect(valueAt(columns, "nope", 1)).toBeNull();
    expect(valueAt({ s: [], a: [] }, "a", 0)).toBeNull();
  });

  it("returns the only value of a single sample", () => {
    expect(valueAt({ s: [3], a: [7] }, "a", 0)).toBe(7);
    expect(valueAt({ s: [3], a: [7] }, "a", 5)).toBe(7);
  });
});

describe("angleAt", () => {
  it("interpolates linearly when no wrap is involved", () => {
    expect(angleAt({ s: [0, 1], h: [80, 100] }, "h", 0.25)).toBeCloseTo(85, 12);
  });

  it("goes the short way through north: 350° → 10° passes 0/360, not 180", () => {
    const columns: Columns = { s: [0, 1], h: [350, 10] };
    expect(wrap(angleAt(columns, "h", 0.5)!)).toBeCloseTo(0, 9); // a plain lerp would give 180
    expect(wrap(angleAt(columns, "h", 0.25)!)).toBeCloseTo(355, 9);
    expect(wrap(angleAt(columns, "h", 0.75)!)).toBeCloseTo(5, 9);
    expect(wrap(angleAt(columns, "h", 1)!)).toBeCloseTo(10, 9);
  });

  it("goes the short way the other way round too: 10° → 350° passes 0", () => {
    const columns: Columns = { s: [0, 1], h: [10, 350] };
    expect(wrap(angleAt(columns, "h", 0.25)!)).toBeCloseTo(5, 9);
    expect(wrap(angleAt(columns, "h", 0.75)!)).toBeCloseTo(355, 9);
  });

  it("takes the short way for angles given outside [0, 360) as well", () => {
    // -10° and 370° are 20° apart (through 0/360), not 380°.
    expect(wrap(angleAt({ s: [0, 1], h: [-10, 370] }, "h", 0.5)!)).toBeCloseTo(0, 9);
  });

  it("is null where a neighbour is null, or the column is missing", () => {
    expect(angleAt({ s: [0, 1], h: [350, null] }, "h", 0.5)).toBeNull();
    expect(angleAt({ s: [0, 1] }, "h", 0.5)).toBeNull();
  });
});

describe("pointAt", () => {
  it("is null without columns or without samples", () => {
    expect(pointAt(null, 1)).toBeNull();
    expect(pointAt(undefined, 1)).toBeNull();
    expect(pointAt({ s: [], x: [], y: [] }, 1)).toBeNull();
  });

  it("interpolates x and y at s", () => {
    const columns: Columns = { s: [0, 10], x: [100, 110], y: [50, 30] };
    expect(pointAt(columns, 2.5)).toEqual([102.5, 45]);
    expect(pointAt(columns, 10)).toEqual([110, 30]);
  });
});

describe("poseAt", () => {
  // Three samples 1 m apart; the middle one has flags tilt|bogie (4|16), the last one every flag.
  // Mutable, so that a test can blank a column.
  const columns = (): Record<string, unknown[]> & { s: number[] } => ({
    s: [0, 1, 2],
    x: [0, 1, 2],
    y: [5, 5, 5],
    z: [1, 2, 3],
    heading_deg: [350, 10, 10],
    pitch_deg: [0, 4, 8],
    roll_deg: [-2, 0, 2],
    tilt_deg: [2, 4, 8],
    rocker_left_deg: [1, 2, 3],
    rocker_right_deg: [-1, -2, -3],
    bogie_left_deg: [0, 10, 20],
    bogie_right_deg: [0, -10, -20],
    clearance_m: [0.5, 0.4, 0.3],
    margin_m: [3, 2, 1],
    flags: [0, 4 | 16, 127],
  });

  it("interpolates every column at s (the heading the short way)", () => {
    const pose = poseAt(columns(), 0.5)!;
    expect(pose.s).toBe(0.5);
    expect([pose.x, pose.y, pose.z]).toEqual([0.5, 5, 1.5]);
    expect(wrap(pose.heading)).toBeCloseTo(0, 9); // 350 → 10, half way
    expect(pose.pitch).toBeCloseTo(2, 12);
    expect(pose.roll).toBeCloseTo(-1, 12);
    expect(pose.tilt).toBeCloseTo(3, 12);
    expect(pose.rockerLeft).toBeCloseTo(1.5, 12);
    expect(pose.rockerRight).toBeCloseTo(-1.5, 12);
    expect(pose.bogieLeft).toBeCloseTo(5, 12);
    expect(pose.bogieRight).toBeCloseTo(-5, 12);
    expect(pose.clearance).toBeCloseTo(0.45, 12);
    expect(pose.margin).toBeCloseTo(2.5, 12);
  });

  it("decodes the flags of the sample at or before s from the bitmask (not interpolated)", () => {
    const c = columns();
    expect(poseAt(c, 0.99)!.flags).toEqual([]); // sample 0 has none
    expect(poseAt(c, 1)!.flags).toEqual(["tilt", "bogie"]); // 4 | 16
    expect(poseAt(c, 1.7)!.flags).toEqual(["tilt", "bogie"]);
    expect(poseAt(c, 2)!.flags).toEqual(FLAG_BITS.map(([, name]) => name)); // 127: all seven, in bit order
  });

  it("decodes each bit to its own name, as the backend's PoseFlag numbers them", () => {
    expect(FLAG_BITS).toEqual([[1, "off_terrain"], [2, "unreachable"], [4, "tilt"], [8, "rocker"],
      [16, "bogie"], [32, "clearance"], [64, "wheel_step"]]);
    for (const [bit, name] of FLAG_BITS) {
      const c: Columns = { s: [0], z: [0], pitch_deg: [0], roll_deg: [0], x: [0], y: [0], flags: [bit] };
      expect(poseAt(c, 0)!.flags).toEqual([name]);
    }
    const c: Columns = { s: [0], z: [0], pitch_deg: [0], roll_deg: [0], x: [0], y: [0], flags: [1 | 32 | 64] };
    expect(poseAt(c, 0)!.flags).toEqual(["off_terrain", "clearance", "wheel_step"]);
  });

  it("is null where z, pitch or roll is null (the solver found no pose)", () => {
    for (const name of ["z", "pitch_deg", "roll_deg"]) {
      const c = columns();
      c[name] = [1, null, 3];
      expect(poseAt(c, 1), name).toBeNull(); // at the sample
      expect(poseAt(c, 0.5), name).toBeNull(); // next to it
      expect(poseAt(c, 2), name).not.toBeNull(); // the last sample has a pose again
    }
  });

  it("keeps a pose with a null clearance or margin (those are optional)", () => {
    const c = columns();
    c.clearance_m = [null, null, null];
    c.margin_m = [null, null, null];
    const pose = poseAt(c, 1)!;
    expect(pose.clearance).toBeNull();
    expect(pose.margin).toBeNull();
  });

  it("defaults missing joint columns to 0, flags to none and clearance to null", () => {
    const pose = poseAt({ s: [0, 1], x: [0, 1], y: [0, 0], z: [0, 0], pitch_deg: [0, 0], roll_deg: [0, 0] }, 0.5)!;
    expect(pose).toMatchObject({ heading: 0, tilt: 0, rockerLeft: 0, rockerRight: 0, bogieLeft: 0, bogieRight: 0,
      clearance: null, margin: null, flags: [] });
  });
});

// Regressions: the rover vanished while playback sat on the last good sample before an
// off-terrain stretch, and interpolated headings could leave [0, 360).
describe("values on a sample's own position", () => {
  const columns = { s: [0, 1, 2], x: [0, 1, 2], y: [0, 0, 0], z: [5, 6, null], heading_deg: [350, 10, 10],
    pitch_deg: [1, 2, null], roll_deg: [0, 0, null] } as unknown as Columns;

  it("a sample keeps its value when the next one has none", () => {
    expect(valueAt(columns, "z", 1)).toBe(6);
    expect(poseAt(columns, 1)?.z).toBe(6);
    expect(valueAt(columns, "z", 1.5)).toBeNull(); // between a value and a gap: none
  });

  it("headings stay in [0, 360)", () => {
    expect(angleAt(columns, "heading_deg", 0.5)).toBeCloseTo(0, 9);
    expect(angleAt(columns, "heading_deg", 0.75)).toBeCloseTo(5, 9);
    expect(angleAt(columns, "heading_deg", 0.25)).toBeCloseTo(355, 9);
  });
});
