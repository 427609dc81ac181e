// The drives slice's rules (state/drives.ts): the list live from events, the selection, the executed pose
// at a playback distance, the ellipse's geometry (compass heading: clockwise from +y), the texts.
import { describe, expect, it } from "vitest";
import type { Drive, DriveComparison, DriveDetail, SlipFit } from "../src/api/client";
import { ellipseRing, executedPoseAt, finalText, nearestSample, residualPlots, selectionOf, slipModelText, slipPlot, summaryRows,
  trackOf, traverseLabel, withDriveEvent } from "../src/state/drives";
import type { Pose } from "../src/state/samples";

const drive = (id: number): Drive => ({ id, plan_id: 1, plan_revision: 3, name: `d${id}`, sol: id, source: "simulation",
  format: "columns", samples: 3, duration_s: 2, distance_m: 3, start: { t_s: 0, x: 0, y: 0, heading_deg: 0 },
  end: { t_s: 2, x: 0, y: 3, heading_deg: 0 }, column_names: [], created_by: "pim", created_at: "2026-12-24T18:02:00Z" });

/** A fake Api that records the name of every method called and answers with ``answer(name)``. */
const recordingApi = (answer: (name: string) => Promise<unknown>) => {
  const asked: string[] = [];
  const api = new Proxy({}, { get: (_t, name) => () => { asked.push(String(name)); return answer(String(name)); } });
  return { api: api as never, asked };
};

const comparison = (s: (number | null)[], extra: Partial<DriveComparison> = {}): DriveComparison => ({
  drive_id: 7, plan_id: 1, plan_revision: 3, distance_m: 3, planned_distance_m: 3,
  summary: { along_m: { rms: 0.1234, max_abs: 0.2, samples: 3 }, heading_deg: { rms: 1.26, max_abs: 2, samples: 3 },
    roll_deg: { rms: null, max_abs: null, samples: 0 } },
  final: { position_error_m: 0.5, along_m: -0.3, cross_m: 0.4, heading_deg: -2.5, executed: { x: -0.4, y: 2.7, heading_deg: 358 },
    predicted: { x: 0, y: 3, heading_deg: 0 } },
  columns: { t_s: s.map((_, i) => i), s, along_m: s.map((v) => (v === null ? null : -v / 10)), cross_m: s.map(() => 0.4) },
  ...extra,
});

const detail = (): DriveDetail => ({ ...drive(7), columns: { t_s: [0, 1, 2], x: [0, -0.2, -0.4], y: [0, 1.5, 2.7],
  heading_deg: [0, 355, 358], z: [1, 1.1, null], pitch_deg: [2, 3, 4], roll_deg: [null, null, null] } });

describe("the drives list", () => {
  it("adds a drive once, in id order, and removes a deleted one", () => {
    let list = withDriveEvent([drive(2)], "drive_added", { drive: drive(1) });
    list = withDriveEvent(list, "drive_added", { drive: drive(2) });
    expect(list.map((d) => d.id)).toEqual([1, 2]);
    expect(withDriveEvent(list, "drive_deleted", { drive_id: 1, name: "d1" }).map((d) => d.id)).toEqual([2]);
  });

  it("shows the newest unless the user chose one that still exists", () => {
    const list = [drive(1), drive(5), drive(3)];
    expect(selectionOf(list, null, false)).toBe(5);
    expect(selectionOf(list, 1, false)).toBe(5); // not chosen: the newest is followed
    expect(selectionOf(list, 1, true)).toBe(1);
    expect(selectionOf([drive(3)], 1, true)).toBe(3); // the chosen one was deleted
    expect(selectionOf([], 1, true)).toBeNull();
  });
});

describe("the executed pose at a playback distance", () => {
  it("takes the sample of nearest s (the first of equals), skipping nulls", () => {
    expect(nearestSample([0, 0, 1.5, null, 2.7], 0)).toBe(0);
    expect(nearestSample([0, 0, 1.5, null, 2.7], 2.0)).toBe(2);
    expect(nearestSample([0, 0, 1.5, null, 2.7], 9)).toBe(4);
    expect(nearestSample([], 1)).toBe(-1);
  });

  it("is the telemetry at that sample, the plan's value where a column is missing", () => {
    const planned = { z: 5, pitch: 9, roll: 1.5, rockerLeft: 0.5, rockerRight: -0.5, bogieLeft: 0, bogieRight: 0 } as Pose;
    const c = comparison([0, 1.5, 2.7]);
    const p = executedPoseAt(detail(), c, 1.4, planned)!;
    expect([p.x, p.y, p.z, p.heading, p.pitch, p.roll, p.rockerLeft]).toEqual([-0.2, 1.5, 1.1, 355, 3, 1.5, 0.5]);
    expect(executedPoseAt(detail(), c, 3, planned)!.z).toBe(5); // no z there: the plan's
    expect(executedPoseAt(detail(), c, 3, null)).toBeNull(); // …and without a plan, no height at all
    expect(executedPoseAt(detail(), { ...c, drive_id: 8 }, 1, planned)).toBeNull(); // another drive's comparison
    expect(executedPoseAt(null, c, 1, planned)).toBeNull();
  });

  it("gives the track without missing positions", () => {
    expect(trackOf(detail())).toEqual([{ x: 0, y: 0 }, { x: -0.2, y: 1.5 }, { x: -0.4, y: 2.7 }]);
  });
});

describe("the uncertainty ellipse", () => {
  it("has its major axis along the compass heading: 90° is east (+x), 0° north (+y)", () => {
    const east = ellipseRing({ x: 10, y: 20 }, 3, 1, 90, 4);
    expect(east[0][0]).toBeCloseTo(13); expect(east[0][1]).toBeCloseTo(20); // t = 0: the major axis' end
    expect(east[1][0]).toBeCloseTo(10); expect(east[1][1]).toBeCloseTo(19); // t = 90°: the minor (cos h, −sin h)
    const north = ellipseRing({ x: 0, y: 0 }, 3, 1, 0, 4);
    expect(north[0][0]).toBeCloseTo(0); expect(north[0][1]).toBeCloseTo(3);
    expect(north[4]).toEqual(north[0]); // closed
  });

  it("puts every point on the ellipse (x'/a)² + (y'/b)² = 1 in its own axes, at 30° (NNE)", () => {
    const h = (30 * Math.PI) / 180, a = 2.5, b = 0.8;
    for (const [x, y] of ellipseRing({ x: 1, y: -2 }, a, b, 30, 36)) {
      const dx = x - 1, dy = y + 2;
      const u = dx * Math.sin(h) + dy * Math.cos(h), w = dx * Math.cos(h) - dy * Math.sin(h);
      expect((u / a) ** 2 + (w / b) ** 2).toBeCloseTo(1, 9);
    }
  });
});

describe("what the panel writes", () => {
  it("writes RMS and maximum with units, a dash where a residual is undefined", () => {
    const rows = summaryRows(comparison([0, 1, 2]));
    expect(rows.find((r) => r.name === "along_m")).toMatchObject({ rms: "0.12 m", max: "0.20 m" });
    expect(rows.find((r) => r.name === "heading_deg")).toMatchObject({ rms: "1.3°", max: "2.0°" });
    expect(rows.find((r) => r.name === "roll_deg")).toMatchObject({ rms: "—", max: "—" });
    expect(rows.find((r) => r.name === "bogie_right_deg")).toMatchObject({ rms: "—", unit: "°" });
    expect(rows).toHaveLength(9);
  });

  it("says short or beyond, left or right, as the signs of the final error mean", () => {
    expect(finalText(comparison([0]))).toBe("0.50 m (0.30 m short, 0.40 m left; heading -2.5°)");
    const c = comparison([0]);
    expect(finalText({ ...c, final: { ...c.final, along_m: 0.1, cross_m: -0.2, heading_deg: 1 } }))
      .toBe("0.50 m (0.10 m beyond, 0.20 m right; heading +1.0°)");
  });

  it("plots the residuals in increasing s", () => {
    const [position] = residualPlots(comparison([0, 2, 1, null]));
    expect(position.x).toEqual([0, 1, 2]);
    expect(position.series[0].values).toEqual([-0, -0.1, -0.2]);
  });

  it("labels a traverse track by plan and sol, or by its plan alone without a sol", () => {
    const t = { drive_id: 1, plan_id: 2, plan_name: "Ridge", name: "field test", sol: 12, x: [], y: [] };
    expect(traverseLabel(t)).toBe("Ridge · sol 12");
    expect(traverseLabel({ ...t, sol: null })).toBe("Ridge");
  });

  it("puts the binned slip ± std and the curve on one slope axis", () => {
    const f = { binned: { slope_deg: [0, 2], mean: [0.01, 0.05], std: [0.01, 0.02], count: [5, 4] },
      curve: { slope_deg: [0, 1, 2], slip: [0, 0.02, 0.04] } } as unknown as SlipFit;
    const p = slipPlot(f);
    expect(p.x).toEqual([0, 1, 2]);
    expect(p.mean).toEqual([0.01, null, 0.05]);
    expect(p.high[2]).toBeCloseTo(0.07);
    expect(p.curve).toEqual([0, 0.02, 0.04]);
  });
});

describe("drive events from the plan's socket", () => {
  it("change only the drives list: no request, no revision", async () => {
    const { Store } = await import("../src/state/store");
    const { applyEvent } = await import("../src/state/planWrites");
    const { EMPTY_DRIVES } = await import("../src/state/drives");
    const store = new Store();
    const { api, asked } = recordingApi(() => Promise.reject(new Error("no")));
    store.set({ view: { plan: { id: 1 }, revision: 4, drives: { ...EMPTY_DRIVES, list: [drive(1)] } } as never });
    const event = (kind: string, payload: unknown) => ({ id: 9, plan_id: 1, revision: 4, kind, payload, author: "pim",
      created_at: "" }) as never;
    await applyEvent({ api, store }, event("drive_added", { drive: drive(2) }));
    expect(store.get().view!.drives!.list.map((d) => d.id)).toEqual([1, 2]);
    await applyEvent({ api, store }, event("drive_deleted", { drive_id: 1, name: "d1" }));
    expect(store.get().view!.drives!.list.map((d) => d.id)).toEqual([2]);
    expect(asked).toEqual([]);
    expect(store.get().view!.revision).toBe(4);
  });
});

describe("the slip model in words", () => {
  const fit = (model: Record<string, number>, fitted = true) => ({ fitted, drives: 5, model: { a: 0, b: 0, c: 0, d: 0,
    sigma: 0.02, samples: 800, slope_min_deg: -7.25, slope_max_deg: 12, ...model } }) as unknown as SlipFit;

  it("writes each term with its sign, leaves out zero ones, and names the slopes it saw", () => {
    expect(slipModelText(fit({ a: 0.01, b: 0.012, d: -0.1632 }))).toBe("slip = 0.010 + 0.0120·θ⁺ − 0.1632·θ⁻ "
      + "(θ⁺ = max(θ, 0), θ⁻ = min(θ, 0), θ the slope along the heading in °; σ 0.020; 5 drives, 800 samples, θ seen -7.3…12.0°)");
    expect(slipModelText(fit({ a: 0.01, e: 0.0004 }))).toContain("0.010 + 0.00040·θ⁻² (");
  });

  it("says when it is not fitted yet", () => {
    expect(slipModelText(fit({}, false))).toMatch(/^Not fitted yet \(5 drives/);
  });
});

describe("plots of columns the telemetry lacks", () => {
  it("are left out and named", async () => {
    const { absentPlots } = await import("../src/state/drives");
    const c = comparison([0, 1, 2]); // along and cross only
    expect(residualPlots(c).map((p) => p.title)).toEqual(["Position residual"]);
    expect(absentPlots(residualPlots(c))).toEqual(["Attitude residual", "Linkage residual"]);
  });
});

describe("loading the drives of a plan", () => {
  it("asks for the slip model, the prediction and the traverse of a plan that has no drive yet", async () => {
    const { Store } = await import("../src/state/store");
    const { DriveLoader } = await import("../src/state/drivesLoad");
    const { EMPTY_DRIVES } = await import("../src/state/drives");
    const store = new Store();
    const answers: Record<string, unknown> = { drives: [], slip: null, traverse: [], prediction: null };
    const { api, asked } = recordingApi((name) => Promise.resolve(answers[name]));
    store.set({ view: { plan: { id: 1 }, terrain: { id: 2 }, revision: 4, drives: { ...EMPTY_DRIVES } } as never });
    const stop = new DriveLoader(api, store).start();
    await new Promise((r) => setTimeout(r, 0));
    expect(asked.sort()).toEqual(["drives", "prediction", "slip", "traverse"]); // each once
    stop();
  });
});
