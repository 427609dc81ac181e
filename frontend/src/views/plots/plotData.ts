// The columns the angle plots show, with the rover's limits as constant lines (pure: tested alone).
import type { RoverGeometry, Simulation } from "../../api/client";
import type { Columns } from "../../state/samples";

export interface SeriesSpec { label: string; colour: string; dash?: number[]; values: (number | null)[] }
// ``yMax``: the top of the y axis, when the data can run far above the interesting range.
export interface PlotSpec { title: string; unit: string; x: number[]; series: SeriesSpec[]; yMax?: number }

const LIMIT = [6, 4];

export function plotSpecs(sim: Simulation, rover: RoverGeometry | null, settings: { safe_distance: number;
  collision_distance: number }): PlotSpec[] {
  const c: Columns = sim.samples!;
  const x = c.s as number[];
  const col = (name: string) => (c[name] as (number | null)[] | undefined) ?? x.map(() => null);
  const flat = (v: number) => x.map(() => v);
  const angles: SeriesSpec[] = [
    { label: "pitch", colour: "#ff7f50", values: col("pitch_deg") },
    { label: "roll", colour: "#40c4ff", values: col("roll_deg") },
    { label: "rocker L", colour: "#c792ea", values: col("rocker_left_deg") },
    { label: "rocker R", colour: "#8e6fd1", values: col("rocker_right_deg") },
    { label: "bogie L", colour: "#9ccc65", values: col("bogie_left_deg") },
    { label: "bogie R", colour: "#5f9e3a", values: col("bogie_right_deg") },
  ];
  const lengths: SeriesSpec[] = [
    { label: "clearance", colour: "#40c4ff", values: col("clearance_m") },
    { label: "hazard margin", colour: "#ffdc00", values: col("margin_m") },
  ];
  if (rover) {
    const l = rover.limits;
    for (const [label, v, colour] of [["tilt limit", l.tilt_deg, "#ff5252"], ["rocker limit", l.rocker_deg, "#c792ea"],
      ["bogie limit", l.bogie_deg, "#9ccc65"]] as const) {
      angles.push({ label: `+${label}`, colour, dash: LIMIT, values: flat(v) });
      angles.push({ label: `−${label}`, colour, dash: LIMIT, values: flat(-v) });
    }
    lengths.push({ label: "min clearance", colour: "#40c4ff", dash: LIMIT, values: flat(l.min_clearance_m) });
  }
  lengths.push({ label: "safe distance", colour: "#ffdc00", dash: LIMIT, values: flat(settings.safe_distance) });
  lengths.push({ label: "collision distance", colour: "#ff2a2a", dash: LIMIT, values: flat(settings.collision_distance) });
  return [
    { title: "Angles", unit: "°", x, series: angles },
    // A margin of 40 m says no more than one of 3 m: the axis stops where decisions are made.
    { title: "Clearance and hazard margin", unit: "m", x, series: lengths,
      yMax: Math.max(3 * settings.safe_distance, 2 * (rover?.limits.min_clearance_m ?? 0), maxOf(col("clearance_m")) * 1.1) },
  ];
}

function maxOf(values: (number | null)[]): number {
  let m = 0;
  for (const v of values) if (v !== null && v > m) m = v;
  return m;
}
