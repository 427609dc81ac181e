// Drawing the overhead view onto its canvas: image, hazards, coloured path, waypoints, the rover's
// playback marker, an insertion hint, scale bar and north arrow.
import type { Point } from "../state/geometry";
import { angleAt, pointAt } from "../state/samples";
import type { PlanView } from "../state/store";

export const CLASS_COLOURS = { safe: "#2ecc40", risky: "#ffdc00", collision: "#ff2a2a" } as const;
const HAZARD = "#ffdc00";

export interface Frame { scale: number; ox: number; oy: number } // screen = (world - o) * scale, y flipped

export const toScreen = (f: Frame, x: number, y: number): [number, number] => [(x - f.ox) * f.scale, (f.oy - y) * f.scale];
export const toWorld = (f: Frame, sx: number, sy: number): [number, number] => [sx / f.scale + f.ox, f.oy - sy / f.scale];

export interface Extras { image: HTMLImageElement; s: number | null; insertHint: Point | null }

export function drawOverhead(ctx: CanvasRenderingContext2D, f: Frame, view: PlanView, extras: Extras): void {
  const { width, height } = ctx.canvas;
  const at = (x: number, y: number) => toScreen(f, x, y);
  ctx.fillStyle = "#120d0b";
  ctx.fillRect(0, 0, width, height);
  const [x0, y0, x1, y1] = view.terrain.info.bounds as [number, number, number, number];
  const [sx0, sy0] = at(x0, y1), [sx1, sy1] = at(x1, y0);
  if (extras.image.complete && extras.image.naturalWidth) ctx.drawImage(extras.image, sx0, sy0, sx1 - sx0, sy1 - sy0);
  for (const h of view.hazards) {
    const [cx, cy] = at(h.x, h.y);
    ctx.beginPath();
    ctx.arc(cx, cy, Math.max(h.radius * f.scale, 2), 0, 2 * Math.PI);
    ctx.fillStyle = "rgba(255, 220, 0, 0.25)";
    ctx.fill();
    ctx.lineWidth = 2;
    ctx.strokeStyle = HAZARD;
    ctx.stroke();
  }
  for (const s of view.suggestions) { // dashed until a person accepts them
    const [cx, cy] = at(s.x, s.y);
    ctx.beginPath();
    ctx.setLineDash([6, 4]);
    ctx.arc(cx, cy, Math.max(s.radius * f.scale, 3), 0, 2 * Math.PI);
    ctx.lineWidth = 2;
    ctx.strokeStyle = HAZARD;
    ctx.stroke();
    ctx.setLineDash([]);
  }
  drawPath(ctx, f, view);
  drawProposal(ctx, f, view);
  // A waypoint whose turn in place sweeps into a hazard's margin gets a ring of that class.
  const turnClass = new Map((view.simulation?.turns ?? []).filter((t) => t.class !== "safe").map((t) => [t.waypoint, t.class]));
  view.waypoints.forEach((w, i) => {
    const [x, y] = at(w.x, w.y);
    const c = turnClass.get(i);
    if (c) {
      ctx.beginPath();
      ctx.arc(x, y, 10, 0, 2 * Math.PI);
      ctx.lineWidth = 3;
      ctx.strokeStyle = CLASS_COLOURS[c];
      ctx.stroke();
    }
    ctx.beginPath();
    ctx.arc(x, y, 6, 0, 2 * Math.PI);
    ctx.fillStyle = "#ffffff";
    ctx.fill();
    ctx.fillStyle = "#000";
    ctx.font = "10px sans-serif";
    ctx.fillText(String(i + 1), x - 3, y + 3);
  });
  if (extras.insertHint) {
    const [x, y] = at(extras.insertHint.x, extras.insertHint.y);
    ctx.beginPath();
    ctx.arc(x, y, 5, 0, 2 * Math.PI);
    ctx.lineWidth = 2;
    ctx.strokeStyle = "#ffffff";
    ctx.stroke();
  }
  if (extras.s !== null) drawMarker(ctx, f, view, extras.s);
  drawScaleAndNorth(ctx, f);
}

function drawPath(ctx: CanvasRenderingContext2D, f: Frame, view: PlanView): void {
  const sim = view.simulation;
  ctx.lineWidth = 4;
  ctx.lineCap = "round";
  const columns = sim?.samples;
  if (!columns || !sim.segments.length) {
    if (view.waypoints.length < 2) return;
    ctx.strokeStyle = "#cccccc";
    ctx.beginPath();
    view.waypoints.forEach((w, i) => { const [x, y] = toScreen(f, w.x, w.y); if (i) ctx.lineTo(x, y); else ctx.moveTo(x, y); });
    ctx.stroke();
    return;
  }
  const ss = columns.s as number[], xs = columns.x as number[], ys = columns.y as number[];
  let i = 0;
  for (const span of sim.segments) {
    ctx.strokeStyle = CLASS_COLOURS[span.class];
    ctx.beginPath();
    ctx.moveTo(...toScreen(f, ...pointAt(columns, span.start_s)!));
    while (i < ss.length && ss[i] <= span.start_s) i++;
    for (; i < ss.length && ss[i] < span.end_s; i++) ctx.lineTo(...toScreen(f, xs[i], ys[i]));
    ctx.lineTo(...toScreen(f, ...pointAt(columns, span.end_s)!));
    ctx.stroke();
  }
}

/** A proposed route as a dashed ghost path, or a cross where the search found it blocked. */
function drawProposal(ctx: CanvasRenderingContext2D, f: Frame, view: PlanView): void {
  const p = view.proposal;
  if (!p) return;
  ctx.save();
  ctx.strokeStyle = "#7fdbff";
  ctx.lineWidth = 3;
  if (p.ok && p.waypoints.length > 1) {
    ctx.setLineDash([10, 6]);
    ctx.beginPath();
    p.waypoints.forEach((w, i) => { const [x, y] = toScreen(f, w.x, w.y); if (i) ctx.lineTo(x, y); else ctx.moveTo(x, y); });
    ctx.stroke();
  } else if (p.blocked_at) {
    const [x, y] = toScreen(f, p.blocked_at.x, p.blocked_at.y);
    ctx.strokeStyle = "#ff2a2a";
    ctx.beginPath();
    ctx.moveTo(x - 10, y - 10); ctx.lineTo(x + 10, y + 10);
    ctx.moveTo(x + 10, y - 10); ctx.lineTo(x - 10, y + 10);
    ctx.stroke();
  }
  ctx.restore();
}

/** The rover at the playback position: a ring with a tick for its heading. */
function drawMarker(ctx: CanvasRenderingContext2D, f: Frame, view: PlanView, s: number): void {
  const columns = view.simulation?.samples;
  const p = pointAt(columns, s);
  if (!p || !columns) return;
  const [x, y] = toScreen(f, ...p);
  ctx.beginPath();
  ctx.arc(x, y, 9, 0, 2 * Math.PI);
  const heading = (angleAt(columns, "heading_deg", s) ?? 0) * Math.PI / 180; // clockwise from north
  ctx.moveTo(x + 9 * Math.sin(heading), y - 9 * Math.cos(heading));
  ctx.lineTo(x + 18 * Math.sin(heading), y - 18 * Math.cos(heading));
  ctx.lineWidth = 3;
  ctx.strokeStyle = "#ffffff";
  ctx.stroke();
}

function drawScaleAndNorth(ctx: CanvasRenderingContext2D, f: Frame): void {
  const { width, height } = ctx.canvas;
  const target = width / 5 / f.scale;
  const nice = 10 ** Math.floor(Math.log10(target));
  const metres = [1, 2, 5].map((k) => k * nice).filter((m) => m <= target).pop() ?? nice;
  const px = metres * f.scale;
  const y = height - 16;
  ctx.fillStyle = "#fff";
  ctx.fillRect(12, y, px, 4);
  ctx.font = "12px sans-serif";
  ctx.fillText(`${metres} m`, 12, y - 4);
  ctx.beginPath();
  ctx.moveTo(width - 20, 12);
  ctx.lineTo(width - 27, 30);
  ctx.lineTo(width - 13, 30);
  ctx.closePath();
  ctx.fill();
  ctx.fillText("N", width - 24, 44);
}
