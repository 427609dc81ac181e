// A small uPlot line chart with its caption (title, unit, a legend of swatches), readable ticks on both
// axes and, when asked, a vertical line at a position (the playback clock's). Given plain data: any
// view or panel can draw one. The residual and slip plots of the Drives panel are made with it.
import uPlot from "uplot";
import "uplot/dist/uPlot.min.css";
import { el } from "./dom";

export interface LineSeries { label: string; colour: string; values: (number | null)[]; dash?: number[]; width?: number;
  points?: boolean; legend?: boolean }
export interface LineChartSpec { title: string; unit: string; xUnit: string; x: number[]; series: LineSeries[];
  /** the y range always includes these (e.g. 0 for a residual) */ include?: number[];
  /** the x axis' end (else the data's) */ xMax?: number }

export interface LineChart { figure: HTMLElement; chart: uPlot; resize(width: number): void; redraw(): void; destroy(): void }

const AXIS = { stroke: "#c8b8ac", grid: { stroke: "#3a2c25" }, font: "11px system-ui, sans-serif", ticks: { size: 4 } };

/** Short tick labels: no trailing zeros, at most 3 decimals. */
const tick = (v: number) => String(Number(v.toFixed(3)));

export function lineChart(parent: HTMLElement, spec: LineChartSpec, width: number, height: number,
  playhead?: () => number | null): LineChart {
  const items = spec.series.filter((s) => s.legend !== false).map((s) =>
    el("li", {}, el("span", { class: `swatch${s.dash ? " dashed" : ""}`, style: `background:${s.colour}` }), s.label));
  const caption = el("figcaption", {}, el("b", {}, `${spec.title} (${spec.unit})`),
    el("ul", { class: "legend plot-legend", "aria-label": `${spec.title} legend` }, ...items));
  const figure = el("figure", { class: "plot", "aria-label": spec.title }, caption);
  parent.append(figure);
  const include = spec.include ?? [];
  const opts: uPlot.Options = {
    width, height,
    scales: { x: { time: false, ...(spec.xMax === undefined ? {} : { range: (_u: uPlot, min: number) =>
      [Math.min(min ?? 0, 0), spec.xMax!] as uPlot.Range.MinMax }) }, y: { range: (_u, min, max) => {
      const lo = Math.min(min ?? 0, ...include), hi = Math.max(max ?? 0, ...include);
      const pad = Math.max((hi - lo) * 0.08, 1e-3);
      return [lo - pad, hi + pad] as uPlot.Range.MinMax;
    } } },
    // Tick labels at least 44 px apart along x and 24 px up y: three or more on each axis at 1280 x 720.
    axes: [{ ...AXIS, size: 28, space: 44, values: (_u, ticks) => ticks.map((t) => `${tick(t)} ${spec.xUnit}`) },
      { ...AXIS, size: 46, space: 24, values: (_u, ticks) => ticks.map(tick) }],
    series: [{ label: spec.xUnit }, ...spec.series.map((s) => ({ label: s.label, stroke: s.colour, width: s.width ?? 1.5,
      dash: s.dash, spanGaps: false, points: s.points ? { show: true, size: 6, fill: s.colour } : { show: false } }))],
    legend: { show: false },
    cursor: { drag: { x: false, y: false } },
    hooks: playhead ? { draw: [(u: uPlot) => {
      const at = playhead();
      if (at === null) return;
      const x = u.valToPos(at, "x", true);
      u.ctx.save();
      u.ctx.strokeStyle = "#ffffff";
      u.ctx.lineWidth = 1.5;
      u.ctx.beginPath();
      u.ctx.moveTo(x, u.bbox.top);
      u.ctx.lineTo(x, u.bbox.top + u.bbox.height);
      u.ctx.stroke();
      u.ctx.restore();
    }] } : {},
  };
  const chart = new uPlot(opts, [spec.x, ...spec.series.map((s) => s.values)] as uPlot.AlignedData, figure);
  return {
    figure, chart,
    resize: (w: number) => chart.setSize({ width: w, height }),
    redraw: () => chart.redraw(false, false),
    destroy: () => { chart.destroy(); figure.remove(); },
  };
}
