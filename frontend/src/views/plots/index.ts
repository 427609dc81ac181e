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
    el("h3", { class: "visually-hidden" }, "Angle plots"), empty, holder); // each chart has its caption
  root.append(section);
  let charts: uPlot[] = [];
  let shown: unknown;

  // The charts fill the holder, whose size the page's layout fixes: the bottom row never grows with
  // them, so the views above keep their size and scale (a click lands where it was aimed). Each
  // chart has the height its caption (title and legend, one line where it fits) leaves; at least
  // MIN_HEIGHT, for ticks on both axes (the card scrolls to them where the row is lower).
  // Both charts have the height of the one with the taller caption, side by side.
  const size = () => {
    const box = holder.getBoundingClientRect();
    const caption = Math.max(0, ...[...holder.querySelectorAll("figcaption")].map((c) => c.getBoundingClientRect().height));
    return { width: Math.max(200, Math.floor(box.width / 2) - 8),
      height: Math.max(MIN_HEIGHT, Math.floor(box.height - caption) - 4) };
  };
  const build = (spec: PlotSpec): uPlot => {
    const caption = captionOf(spec);
    const box = el("figure", { class: "plot" }, caption);
    holder.append(box);
    const axis = { stroke: "#c8b8ac", grid: { stroke: "#3a2c25" }, font: "11px system-ui, sans-serif", ticks: { size: 4 } };
    const opts: uPlot.Options = {
      ...size(),
      scales: { x: { time: false }, y: spec.yMax === undefined ? {} : { range: (_u, min, max) =>
        [Math.min(min, 0), Math.min(Math.max(max, 0.1), spec.yMax!)] as uPlot.Range.MinMax } },
      // Tick labels at least 40 px apart along x and 22 px up y: three or more on each axis.
      axes: [{ ...axis, size: 26, space: 40, values: (_u, ticks) => ticks.map((t) => `${t} m`) },
        { ...axis, size: 40, space: 22 }],
      series: [{ label: "s (m)" }, ...spec.series.map((s) => ({
        label: s.label, stroke: s.colour, width: s.dash ? 1 : 1.5, dash: s.dash, points: { show: false },
      }))],
      legend: { show: false }, // one compact legend per chart instead (legendOf): the limits are one entry
      cursor: { drag: { x: false, y: false } },
      hooks: { draw: [(u: uPlot) => drawPlayhead(u, playback.get().s)] },
    };
    const chart = new uPlot(opts, [spec.x, ...spec.series.map((s) => s.values)] as uPlot.AlignedData, box);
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
    for (const c of charts) c.setSize(size()); // the first was sized before the second's caption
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

const MIN_HEIGHT = 130; // px of chart (plotting area and x axis): three ticks up the y axis

/** The chart's title, then its series as swatches; the dashed limit lines are a single "limits" entry. */
function captionOf(spec: PlotSpec): HTMLElement {
  const items = spec.series.filter((s) => !s.dash).map((s) =>
    el("li", {}, el("span", { class: "swatch", style: `background:${s.colour}` }), s.label));
  if (spec.series.some((s) => s.dash)) items.push(el("li", {}, el("span", { class: "swatch dashed" }), "limits"));
  return el("figcaption", {}, el("b", {}, `${spec.title} (${spec.unit})`),
    el("ul", { class: "legend plot-legend", "aria-label": `${spec.title} legend` }, ...items));
}
