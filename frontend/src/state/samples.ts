// Reading the simulation's sample columns at a distance along the path.

/**
 * Sample columns by name, as the readers below take them: the simulation's ``SimulationSamples``
 * (api/client.ts), or any subset of its columns (a test's few).
 */
export type Columns = { readonly s: readonly number[] } & Readonly<Partial<Record<string, readonly unknown[]>>>;

/** Index of the last sample at or before ``s`` (0 before the start), by binary search. */
export function sampleIndex(ss: ArrayLike<number>, s: number): number {
  let lo = 0, hi = ss.length - 1;
  if (hi < 0) return -1;
  if (s >= ss[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (ss[mid] <= s) lo = mid;
    else hi = mid;
  }
  return lo;
}

/** Column ``name`` linearly interpolated at ``s``; null between samples where either has no value. */
export function valueAt(columns: Columns, name: string, s: number): number | null {
  const ss = columns.s as number[], v = columns[name] as (number | null)[] | undefined;
  if (!v || !ss.length) return null;
  const i = sampleIndex(ss, s), j = Math.min(i + 1, ss.length - 1);
  const a = v[i], b = v[j];
  const t = ss[j] === ss[i] ? 0 : Math.max(0, Math.min(1, (s - ss[i]) / (ss[j] - ss[i])));
  // On a sample itself its own value counts, even when the next sample has none (off the terrain).
  if (t === 0 && typeof a === "number") return a;
  if (t === 1 && typeof b === "number") return b;
  if (typeof a !== "number" || typeof b !== "number") return null;
  return a + t * (b - a);
}

/** Interpolate an angle in degrees the short way round (headings wrap at 360). */
export function angleAt(columns: Columns, name: string, s: number): number | null {
  const ss = columns.s as number[], v = columns[name] as (number | null)[] | undefined;
  if (!v || !ss.length) return null;
  const i = sampleIndex(ss, s), j = Math.min(i + 1, ss.length - 1);
  const a = v[i], b = v[j];
  if (typeof a !== "number" || typeof b !== "number") return null;
  const t = ss[j] === ss[i] ? 0 : Math.max(0, Math.min(1, (s - ss[i]) / (ss[j] - ss[i])));
  const d = ((((b - a) % 360) + 540) % 360) - 180;
  return (((a + t * d) % 360) + 360) % 360;
}

/** The world (x, y) of the path at ``s``, or null without samples. */
export function pointAt(columns: Columns | null | undefined, s: number): [number, number] | null {
  if (!columns || !(columns.s as number[]).length) return null;
  return [valueAt(columns, "x", s)!, valueAt(columns, "y", s)!];
}

// PoseFlag bits of the backend (wits.rover.flags), in its order.
export const FLAG_BITS: [number, string][] = [[1, "off_terrain"], [2, "unreachable"], [4, "tilt"], [8, "rocker"],
  [16, "bogie"], [32, "clearance"], [64, "wheel_step"]];

export interface Pose {
  s: number; x: number; y: number; z: number; heading: number; pitch: number; roll: number; tilt: number;
  rockerLeft: number; rockerRight: number; bogieLeft: number; bogieRight: number; clearance: number | null;
  margin: number | null; flags: string[];
}

/** The rover's pose at ``s``, or null where the solver found none (off the terrain, unreachable). */
export function poseAt(columns: Columns, s: number): Pose | null {
  const get = (name: string) => valueAt(columns, name, s);
  const z = get("z"), pitch = get("pitch_deg"), roll = get("roll_deg");
  if (z === null || pitch === null || roll === null) return null;
  const i = sampleIndex(columns.s as number[], s);
  const bits = (columns.flags as number[] | undefined)?.[i] ?? 0;
  const flags = FLAG_BITS.filter(([bit]) => bits & bit).map(([, name]) => name);
  return {
    s, x: get("x")!, y: get("y")!, z, heading: angleAt(columns, "heading_deg", s) ?? 0, pitch, roll,
    tilt: get("tilt_deg") ?? 0, rockerLeft: get("rocker_left_deg") ?? 0, rockerRight: get("rocker_right_deg") ?? 0,
    bogieLeft: get("bogie_left_deg") ?? 0, bogieRight: get("bogie_right_deg") ?? 0, clearance: get("clearance_m"),
    margin: get("margin_m"), flags,
  };
}
