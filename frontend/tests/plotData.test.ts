import { describe, expect, it } from "vitest";
import type { RoverGeometry, Simulation } from "../src/api/client";
import { type PlotSpec, plotSpecs } from "../src/views/plots/plotData";
import m2020json from "./fixtures/m2020.json";

// The real m2020 preset (wits.rovers.get("m2020").model_dump()): limits tilt 30°, rocker 7°,
// bogie 17°, min clearance 0.15 m.
const m2020 = m2020json as RoverGeometry;
const SETTINGS = { safe_distance: 1.5, collision_distance: 0.3 };

/** A three-sample simulation by hand; `columns` replaces or removes (undefined) sample columns. */
function simulation(columns: Record<string, (number | null)[] | undefined> = {}): Simulation {
  const samples: Record<string, (number | string | null)[]> = {
    s: [0, 0.5, 1],
    pitch_deg: [1, 2, 3],
    roll_deg: [-1, -2, -3],
    rocker_left_deg: [0.5, 1, 1.5],
    rocker_right_deg: [-0.5, -1, -1.5],
    bogie_left_deg: [4, 5, 6],
    bogie_right_deg: [-4, -5, -6],
    clearance_m: [0.4, null, 0.2], // a sample without a pose
    margin_m: [2, 1, 0],
  };
  for (const [name, values] of Object.entries(columns)) {
    if (values === undefined) delete samples[name];
    else samples[name] = values;
  }
  return {
    revision: 1,
    samples,
    segments: [],
    violations: [],
    hazards: [],
    summary: { length_m: 1, safe_m: 1, risky_m: 0, collision_m: 0, violations: 0 },
  } as unknown as Simulation; // only the fields the plots read
}

/** The series of a plot by label. */
const byLabel = (plot: PlotSpec) => Object.fromEntries(plot.series.map((s) => [s.label, s]));

describe("plotSpecs", () => {
  it("makes an angle plot and a length plot over the samples' distance", () => {
    const [angles, lengths] = plotSpecs(simulation(), m2020, SETTINGS);
    expect(angles).toMatchObject({ title: "Angles", unit: "°", x: [0, 0.5, 1] });
    expect(lengths).toMatchObject({ title: "Clearance and hazard margin", unit: "m", x: [0, 0.5, 1] });
  });

  it("takes the data series straight from the columns (nulls kept: uPlot draws gaps)", () => {
    const [angles, lengths] = plotSpecs(simulation(), null, SETTINGS);
    const a = byLabel(angles), l = byLabel(lengths);
    expect(a["pitch"].values).toEqual([1, 2, 3]);
    expect(a["roll"].values).toEqual([-1, -2, -3]);
    expect(a["rocker L"].values).toEqual([0.5, 1, 1.5]);
    expect(a["rocker R"].values).toEqual([-0.5, -1, -1.5]);
    expect(a["bogie L"].values).toEqual([4, 5, 6]);
    expect(a["bogie R"].values).toEqual([-4, -5, -6]);
    expect(l["clearance"].values).toEqual([0.4, null, 0.2]);
    expect(l["hazard margin"].values).toEqual([2, 1, 0]);
    // Data series are solid; only the reference lines are dashed.
    for (const s of [...angles.series, ...lengths.series.slice(0, 2)]) expect(s.dash).toBeUndefined();
  });

  it("turns a missing column into nulls of the right length", () => {
    const [angles, lengths] = plotSpecs(simulation({ bogie_right_deg: undefined, margin_m: undefined }), null, SETTINGS);
    expect(byLabel(angles)["bogie R"].values).toEqual([null, null, null]);
    expect(byLabel(lengths)["hazard margin"].values).toEqual([null, null, null]);
  });

  it("draws the rover's limits as constant dashed lines at ±limit", () => {
    const [angles, lengths] = plotSpecs(simulation(), m2020, SETTINGS);
    const a = byLabel(angles);
    // Labels use the typographic minus (U+2212), as shown in the legend.
    for (const [name, limit] of [["tilt limit", 30], ["rocker limit", 7], ["bogie limit", 17]] as const) {
      expect(a[`+${name}`].values).toEqual([limit, limit, limit]);
      expect(a[`−${name}`].values).toEqual([-limit, -limit, -limit]);
      expect(a[`+${name}`].dash).toBeDefined();
      expect(a[`−${name}`].colour).toBe(a[`+${name}`].colour);
    }
    expect(byLabel(lengths)["min clearance"]).toMatchObject({ values: [0.15, 0.15, 0.15], dash: expect.any(Array) });
  });

  it("takes the limits from the geometry given, not from fixed numbers", () => {
    const custom = { ...m2020, limits: { ...m2020.limits, tilt_deg: 12, min_clearance_m: 0.05 } };
    const [angles, lengths] = plotSpecs(simulation(), custom, SETTINGS);
    expect(byLabel(angles)["+tilt limit"].values).toEqual([12, 12, 12]);
    expect(byLabel(lengths)["min clearance"].values).toEqual([0.05, 0.05, 0.05]);
  });

  it("draws no limit lines without a rover geometry", () => {
    const [angles, lengths] = plotSpecs(simulation(), null, SETTINGS);
    expect(angles.series.map((s) => s.label)).toEqual(["pitch", "roll", "rocker L", "rocker R", "bogie L", "bogie R"]);
    expect(lengths.series.map((s) => s.label)).toEqual(["clearance", "hazard margin", "safe distance",
      "collision distance"]);
  });

  it("draws the plan's safe and collision distances as constant lines, with or without a rover", () => {
    for (const rover of [m2020, null]) {
      const l = byLabel(plotSpecs(simulation(), rover, { safe_distance: 2, collision_distance: -0.25 })[1]);
      expect(l["safe distance"]).toMatchObject({ values: [2, 2, 2], dash: expect.any(Array) });
      // A negative collision distance is allowed (docs/design.md §6) and drawn as given.
      expect(l["collision distance"]).toMatchObject({ values: [-0.25, -0.25, -0.25], dash: expect.any(Array) });
    }
  });

  it("gives every series one value per sample", () => {
    for (const plot of plotSpecs(simulation(), m2020, SETTINGS))
      for (const s of plot.series) expect(s.values, s.label).toHaveLength(3);
  });
});
