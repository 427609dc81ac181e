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

  const width = () => Math.max(240, Math.floor(holder.getBoundingClientRect().width / 2) - 8);
  const build = (spec: PlotSpec): uPlot => {
    const opts: uPlot.Options = {
      title: `${spec.title} (${spec.unit})`, width: width(), height: 170,
      scales: { x: { time: false }, y: spec.yMax === undefined ? {} : { range: (_u, min, max) =>
        [Math.min(min, 0), Math.min(Math.max(max, 0.1), spec.yMax!)] as uPlot.Range.MinMax } },
      axes: [{ stroke: "#c8b8ac", grid: { stroke: "#3a2c25" }, label: "distance (m)" },
        { stroke: "#c8b8ac", grid: { stroke: "#3a2c25" } }],
      series: [{ label: "s (m)" }, ...spec.series.map((s) => ({
        label: s.label, stroke: s.colour, width: s.dash ? 1 : 1.5, dash: s.dash, points: { show: false },
      }))],
      legend: { live: false },
      cursor: { drag: { x: false, y: false } },
      hooks: { draw: [(u: uPlot) => drawPlayhead(u, playback.get().s)] },
    };
    const chart = new uPlot(opts, [spec.x, ...spec.series.map((s) => s.values)] as uPlot.AlignedData, holder);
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
    empty.hidden = Boolean(sim?.samples);
    if (!view || !sim?.samples) return;
    charts = plotSpecs(sim, view.rover, view.plan.settings).map(build);
    section.dataset.ready = "true";
  };
  const unsubscribeStore = store.subscribe(render);
  const unsubscribeClock = playback.subscribe(() => { for (const c of charts) c.redraw(false, false); });
  const observer = new ResizeObserver(() => { for (const c of charts) c.setSize({ width: width(), height: 170 }); });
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
