// The "Angle plots" region: pitch, roll, rocker and bogie angles, clearance and hazard margin
// against distance (uPlot), with the rover's limits as dashed lines, a cursor line that follows the
// playback clock, and a click that seeks there.
import uPlot from "uplot";
import "uplot/dist/uPlot.min.css";
import type { PlanContext } from "../../state/context";
import { el, Panel } from "../../ui/dom";
import { PlotSpec, plotSpecs } from "./plotData";

export function mountPlots(root: HTMLElement, { store, playback }: PlanContext): Panel {
  const holder = el("div", { class: "plots-holder" });
  const empty = el("p", {}, "The plots appear once the path has two waypoints.");
  const section = el("section", { "aria-label": "Angle plots", class: "card plots", "data-ready": "false" },
    el("h3", {}, "Angle plots"), empty, holder);
  root.append(section);
  let charts: uPlot[] = [];
  let shown: unknown;

  // The charts fill the holder, whose size the page's layout fixes: the bottom row never grows with
  // them, so the views above keep their size and scale (a click lands where it was aimed).
  const size = () => {
    const box = holder.getBoundingClientRect();
    return { width: Math.max(200, Math.floor(box.width / 2) - 8), height: Math.max(110, Math.floor(box.height) - 52) };
  };
  const build = (spec: PlotSpec): uPlot => {
    const opts: uPlot.Options = {
      title: `${spec.title} (${spec.unit}) against distance (m)`, ...size(),
      scales: { x: { time: false }, y: spec.yMax === undefined ? {} : { range: (_u, min, max) =>
        [Math.min(min, 0), Math.min(Math.max(max, 0.1), spec.yMax!)] as uPlot.Range.MinMax } },
      axes: [{ stroke: "#c8b8ac", grid: { stroke: "#3a2c25" }, size: 30 },
        { stroke: "#c8b8ac", grid: { stroke: "#3a2c25" } }],
      series: [{ label: "s (m)" }, ...spec.series.map((s) => ({
        label: s.label, stroke: s.colour, width: s.dash ? 1 : 1.5, dash: s.dash, points: { show: false },
      }))],
      legend: { show: false }, // one compact legend per chart instead (legendOf): the limits are one entry
      cursor: { drag: { x: false, y: false } },
      hooks: { draw: [(u: uPlot) => drawPlayhead(u, playback.get().s)] },
    };
    const box = el("figure", { class: "plot" });
    holder.append(box);
    const chart = new uPlot(opts, [spec.x, ...spec.series.map((s) => s.values)] as uPlot.AlignedData, box);
    box.append(legendOf(spec));
    chart.over.addEventListener("click", () => {
      const left = chart.cursor.left;
      if (left !== undefined && left >= 0) playback.seek(chart.posToVal(left, "x"));
    });
    return chart;
  };

  const render = () => {
    const view = store.get().view;
    const sim = view?.simulation;
    const key = [sim, view?.rover, view?.plan.settings];
    if (shown && (shown as unknown[]).every((v, i) => v === key[i])) return;
    shown = key;
    for (const c of charts) c.destroy();
    charts = [];
    holder.replaceChildren();
    empty.hidden = Boolean(sim?.samples);
    if (!view || !sim?.samples) return;
    charts = plotSpecs(sim, view.rover, view.plan.settings).map(build);
    section.dataset.ready = "true";
  };
  const unsubscribeStore = store.subscribe(render);
  const unsubscribeClock = playback.subscribe(() => { for (const c of charts) c.redraw(false, false); });
  const observer = new ResizeObserver(() => { for (const c of charts) c.setSize(size()); });
  observer.observe(holder);
  render();
  return {
    dispose: () => {
      unsubscribeStore();
      unsubscribeClock();
      observer.disconnect();
      for (const c of charts) c.destroy();
      section.remove();
    },
  };
}

/** A vertical line at the playback position, over the plotting area. */
function drawPlayhead(u: uPlot, s: number): void {
  const x = u.valToPos(s, "x", true);
  const ctx = u.ctx;
  ctx.save();
  ctx.strokeStyle = "#ffffff";
  ctx.lineWidth = 2;
  ctx.beginPath();
  ctx.moveTo(x, u.bbox.top);
  ctx.lineTo(x, u.bbox.top + u.bbox.height);
  ctx.stroke();
  ctx.restore();
}

/** The chart's series as one line of swatches; the dashed limit lines are a single "limits" entry. */
function legendOf(spec: PlotSpec): HTMLElement {
  const items = spec.series.filter((s) => !s.dash).map((s) =>
    el("li", {}, el("span", { class: "swatch", style: `background:${s.colour}` }), s.label));
  if (spec.series.some((s) => s.dash)) items.push(el("li", {}, el("span", { class: "swatch dashed" }), "limits (dashed)"));
  return el("ul", { class: "legend plot-legend", "aria-label": `${spec.title} legend` }, ...items);
}
