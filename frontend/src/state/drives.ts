// The plan's executed drives as the store holds them (``view.drives``): the list, the drive selected
// (by default the newest) with its columns and its comparison with the plan, the slip model, the plan's
// predicted waypoints and the terrain's traverse. The Drives panel, the overhead view, the 3D view and
// the close-up all read this slice; none calls another. Pure: the loading is state/drivesLoad.ts.
import type { Drive, DriveComparison, DriveDetail, Prediction, SlipFit, TraverseTrack } from "../api/client";
import type { Point } from "./geometry";
import type { Pose } from "./samples";

export interface DriveSlice {
  list: Drive[];
  selected: number | null; // the drive shown (null: none yet)
  chosen: boolean; // the user picked it; otherwise the newest is followed as drives arrive
  detail: DriveDetail | null; // the selected drive's columns (null while loading)
  comparison: DriveComparison | null; // the selected drive against its plan
  slip: SlipFit | null;
  prediction: Prediction | null;
  traverse: TraverseTrack[];
}

export const EMPTY_DRIVES: DriveSlice = { list: [], selected: null, chosen: false, detail: null, comparison: null,
  slip: null, prediction: null, traverse: [] };

/** The list after a ``drive_added`` (payload ``{drive}``) or ``drive_deleted`` (``{drive_id}``) event. */
export function withDriveEvent(list: Drive[], kind: string, payload: Record<string, unknown>): Drive[] {
  if (kind === "drive_added") {
    const d = payload.drive as Drive;
    return [...list.filter((x) => x.id !== d.id), d].sort((a, b) => a.id - b.id);
  }
  if (kind === "drive_deleted") return list.filter((x) => x.id !== payload.drive_id);
  return list;
}

/** Which drive to show: the user's choice while it exists, else the newest (the last stored). */
export function selectionOf(list: Drive[], selected: number | null, chosen: boolean): number | null {
  if (chosen && list.some((d) => d.id === selected)) return selected;
  return list.length ? list.reduce((a, b) => (b.id > a.id ? b : a)).id : null;
}

const RESIDUALS: [string, string, string][] = [
  ["along_m", "along-track", "m"], ["cross_m", "cross-track", "m"], ["heading_deg", "heading", "°"],
  ["pitch_deg", "pitch", "°"], ["roll_deg", "roll", "°"], ["rocker_left_deg", "rocker L", "°"],
  ["rocker_right_deg", "rocker R", "°"], ["bogie_left_deg", "bogie L", "°"], ["bogie_right_deg", "bogie R", "°"]];

export interface SummaryRow { name: string; label: string; unit: string; rms: string; max: string }

const fixed = (v: number | null | undefined, unit: string) =>
  v === null || v === undefined ? "—" : unit === "m" ? `${v.toFixed(2)} m` : `${v.toFixed(1)}${unit}`;

/** The summary table's rows: per residual its RMS and maximum |value| with units ("—" where undefined). */
export function summaryRows(c: DriveComparison): SummaryRow[] {
  return RESIDUALS.map(([name, label, unit]) => ({ name, label, unit, rms: fixed(c.summary[name]?.rms, unit),
    max: fixed(c.summary[name]?.max_abs, unit) }));
}

/** The final error in words: "0.42 m (0.40 m short, 0.12 m left)". */
export function finalText(c: DriveComparison): string {
  const f = c.final;
  const along = `${Math.abs(f.along_m).toFixed(2)} m ${f.along_m < 0 ? "short" : "beyond"}`;
  const cross = `${Math.abs(f.cross_m).toFixed(2)} m ${f.cross_m > 0 ? "left" : "right"}`;
  return `${f.position_error_m.toFixed(2)} m (${along}, ${cross}; heading ${f.heading_deg >= 0 ? "+" : ""}${f.heading_deg.toFixed(1)}°)`;
}

export interface Series { label: string; colour: string; values: (number | null)[] }
export interface ResidualPlot { title: string; unit: string; x: number[]; series: Series[]; xMax: number }

/** The residual plots over distance along the plan: positions (m), attitude (°), linkage (°). The
 * samples are put in order of ``s`` (a plot's x must increase; a turn in place holds ``s``). A plot with
 * no value at all (telemetry without those columns) is left out (``absentPlots`` names it). */
export function residualPlots(c: DriveComparison): ResidualPlot[] {
  const s = c.columns.s ?? [];
  const order = s.map((_, i) => i).filter((i) => s[i] !== null).sort((a, b) => s[a]! - s[b]! || a - b);
  const x = order.map((i) => s[i]!);
  const col = (name: string) => order.map((i) => c.columns[name]?.[i] ?? null);
  const series = (items: [string, string, string][]) => items.map(([name, label, colour]) => ({ label, colour, values: col(name) }));
  // The axis runs over the whole plan: a drive that fell short ends short of the axis' end.
  const xMax = Math.max(c.planned_distance_m, x[x.length - 1] ?? 0);
  return ([
    { title: "Position residual", unit: "m", x, series: series([["along_m", "along-track", "#ff7f50"], ["cross_m", "cross-track (+ left)", "#40c4ff"]]) },
    { title: "Attitude residual", unit: "°", x, series: series([["heading_deg", "heading", "#ffdc00"], ["pitch_deg", "pitch", "#ff7f50"],
      ["roll_deg", "roll", "#40c4ff"]]) },
    { title: "Linkage residual", unit: "°", x, series: series([["rocker_left_deg", "rocker L", "#c792ea"],
      ["rocker_right_deg", "rocker R", "#8e6fd1"], ["bogie_left_deg", "bogie L", "#9ccc65"], ["bogie_right_deg", "bogie R", "#5f9e3a"]]) },
  ] as Omit<ResidualPlot, "xMax">[]).map((p) => ({ ...p, xMax })).filter(hasValues);
}

const hasValues = (p: ResidualPlot) => p.series.some((s) => s.values.some((v) => v !== null));

/** The residual plots without a value (their columns are not in the drive's telemetry), by title, of
 * those :func:`residualPlots` made. */
export function absentPlots(plots: readonly ResidualPlot[]): string[] {
  const shown = new Set(plots.map((p) => p.title));
  return ["Position residual", "Attitude residual", "Linkage residual"].filter((t) => !shown.has(t));
}

/** Index of the sample whose ``s`` is nearest ``at`` (the first of equals); -1 without samples. */
export function nearestSample(s: readonly (number | null)[], at: number): number {
  let best = -1, gap = Infinity;
  for (let i = 0; i < s.length; i++) {
    const v = s[i];
    if (v === null || v === undefined) continue;
    const d = Math.abs(v - at);
    if (d < gap) { gap = d; best = i; }
  }
  return best;
}

/**
 * The executed pose at playback distance ``at``: the telemetry sample whose comparison ``s`` (its
 * distance along the plan) is nearest. Absent attitude or linkage columns are taken from ``planned``
 * (the simulated pose there), so the ghost shows what was measured and no more; null without data.
 */
export function executedPoseAt(detail: DriveDetail | null, comparison: DriveComparison | null, at: number,
  planned: Pose | null): Pose | null {
  if (!detail || !comparison || comparison.drive_id !== detail.id) return null;
  const i = nearestSample(comparison.columns.s ?? [], at);
  if (i < 0) return null;
  const v = (name: string) => detail.columns[name]?.[i] ?? null;
  const x = v("x"), y = v("y"), heading = v("heading_deg");
  const z = v("z") ?? planned?.z ?? null;
  if (x === null || y === null || heading === null || z === null) return null;
  const or = (name: string, fallback: number | undefined) => v(name) ?? fallback ?? 0;
  return { s: comparison.columns.s![i]!, x, y, z, heading, pitch: or("pitch_deg", planned?.pitch),
    roll: or("roll_deg", planned?.roll), tilt: 0, rockerLeft: or("rocker_left_deg", planned?.rockerLeft),
    rockerRight: or("rocker_right_deg", planned?.rockerRight), bogieLeft: or("bogie_left_deg", planned?.bogieLeft),
    bogieRight: or("bogie_right_deg", planned?.bogieRight), clearance: null, margin: null, flags: [] };
}

/** The executed track's x, y points (samples without a position left out). */
export function trackOf(detail: DriveDetail | null): Point[] {
  if (!detail) return [];
  const xs = detail.columns.x ?? [], ys = detail.columns.y ?? [];
  const out: Point[] = [];
  for (let i = 0; i < xs.length; i++) if (xs[i] !== null && ys[i] !== null) out.push({ x: xs[i]!, y: ys[i]! });
  return out;
}

/**
 * An ellipse as a closed ring of ``n`` + 1 points: semi-axes ``a`` (major) and ``b`` about ``centre``,
 * the major axis along compass heading ``headingDeg`` (clockwise from north, +y: direction
 * (sin h, cos h); the minor axis along (cos h, −sin h)).
 */
export function ellipseRing(centre: Point, a: number, b: number, headingDeg: number, n = 48): [number, number][] {
  const h = (headingDeg * Math.PI) / 180;
  const major = [Math.sin(h), Math.cos(h)], minor = [Math.cos(h), -Math.sin(h)];
  const ring: [number, number][] = [];
  for (let k = 0; k <= n; k++) {
    const t = (2 * Math.PI * (k % n)) / n, u = a * Math.cos(t), w = b * Math.sin(t);
    ring.push([centre.x + u * major[0] + w * minor[0], centre.y + u * major[1] + w * minor[1]]);
  }
  return ring;
}

/** A traverse track's label: "plan name · sol N" (the plan's name alone where the drive has no sol). */
export function traverseLabel(t: TraverseTrack): string {
  return t.sol === null ? t.plan_name : `${t.plan_name} · sol ${t.sol}`;
}

/** A drive's line in the list: "name · sol 12 · simulation · 3.02 m · 24 Dec 18:02 by pim". */
export function driveLine(d: Drive): string {
  const when = new Date(d.created_at);
  const at = Number.isNaN(when.getTime()) ? d.created_at
    : `${when.toISOString().slice(0, 10)} ${when.toISOString().slice(11, 16)} UTC`;
  return [d.sol === null ? null : `sol ${d.sol}`, d.source, `${d.distance_m.toFixed(2)} m`, `${at} by ${d.created_by}`]
    .filter(Boolean).join(" · ");
}

/** The slip plot's data: the binned measurements (mean ± std) and the fitted curve, over slope (°). */
export function slipPlot(f: SlipFit): { x: number[]; mean: (number | null)[]; low: (number | null)[]; high: (number | null)[];
  curve: (number | null)[] } {
  const bins = f.binned.slope_deg ?? [], curveX = f.curve.slope_deg ?? [];
  const x = [...new Set([...bins, ...curveX])].sort((p, q) => p - q);
  const at = (xs: number[], ys: number[] | undefined) => x.map((v) => { const i = xs.indexOf(v); return i < 0 || !ys ? null : ys[i]; });
  const mean = at(bins, f.binned.mean), std = at(bins, f.binned.std);
  return { x, mean, low: mean.map((m, i) => (m === null ? null : m - (std[i] ?? 0))),
    high: mean.map((m, i) => (m === null ? null : m + (std[i] ?? 0))), curve: at(curveX, f.curve.slip) };
}

/** A signed term of the model: " + 0.0120·θ⁺", " − 0.1632·θ⁻" (nothing for a zero coefficient). */
const term = (v: number | undefined, digits: number, what: string) =>
  !v ? "" : ` ${v < 0 ? "−" : "+"} ${Math.abs(v).toFixed(digits)}·${what}`;

/** The model in words: "slip = 0.010 + 0.0120·θ⁺ − 0.0020·θ⁻ (θ⁺ = max(θ, 0), θ⁻ = min(θ, 0); σ 0.020; 5 drives, …)".
 * The terms are those the server's model has (a downhill quadratic ``e`` where it fits one). */
export function slipModelText(f: SlipFit): string {
  if (!f.fitted) return `Not fitted yet (${f.drives} drive${f.drives === 1 ? "" : "s"}, too few measurements): predictions assume no slip.`;
  const m = f.model as SlipFit["model"] & { e?: number };
  return `slip = ${m.a.toFixed(3)}${term(m.b, 4, "θ⁺")}${term(m.c, 5, "θ⁺²")}${term(m.d, 4, "θ⁻")}${term(m.e, 5, "θ⁻²")}`
    + ` (θ⁺ = max(θ, 0), θ⁻ = min(θ, 0), θ the slope along the heading in °; σ ${m.sigma.toFixed(3)}; `
    + `${f.drives} drive${f.drives === 1 ? "" : "s"}, ${m.samples} samples, θ seen ${m.slope_min_deg.toFixed(1)}…${m.slope_max_deg.toFixed(1)}°)`;
}
