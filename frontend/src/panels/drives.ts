// "Drives": the plan's executed drives (live), the drive job's progress while the rover drives, and for
// the drive selected (the newest by default) its comparison with the plan: a summary table (RMS and
// maximum of each residual, the final error), the residuals over distance, the slip model, and
// Continue from here. The data is the store's drives slice (state/drives.ts, loaded by
// state/drivesLoad.ts), which the overhead, 3D and close-up views draw from too.
import { ENDED, errorMessage, type JobOut } from "../api/client";
import type { PlanContext } from "../state/context";
import { absentPlots, driveLine, finalText, residualPlots, slipModelText, slipPlot, summaryRows } from "../state/drives";
import { DriveLoader } from "../state/drivesLoad";
import { el, jobProgress, Panel } from "../ui/dom";
import { type LineChart, lineChart } from "../ui/lineChart";

const CREATES_PLANS = ["planner", "admin"]; // POST …/continue needs the global planner role (api/deps.py Planner)

export function mountDrives(root: HTMLElement, { api, store, playback, jobs }: PlanContext): Panel {
  const list = el("ul", { class: "rows drive-list", "aria-label": "Executed drives" });
  const empty = el("p", { class: "note" }, "No drive yet: send the approved plan to the rover, or import its telemetry.");
  const progress = jobProgress("Drive job progress", (id) => void jobs.cancel(id));
  const driving = el("p", { class: "note", role: "status", "aria-label": "Drive job" });
  const final = el("p", { class: "drive-final", "aria-label": "Final position error" });
  const table = el("table", { class: "residuals", "aria-label": "Residual summary" });
  const plots = el("div", { class: "drive-plots" });
  const missing = el("p", { class: "note" });
  const slipText = el("p", { class: "note", "aria-label": "Slip model" });
  const slipHolder = el("div", { class: "drive-plots" });
  const next = el("button", { type: "button", hidden: "" }, "Continue from here");
  const message = el("p", { class: "note", role: "alert" });
  const detail = el("div", { class: "drive-detail", hidden: "" }, el("h4", {}, "Predicted against executed"), final, table,
    plots, missing, next, message);
  const section = el("section", { "aria-label": "Drives", class: "card drives" }, el("h3", {}, "Drives"), driving,
    progress.row, empty, list, detail, el("h4", {}, "Slip model"), slipText, slipHolder);
  root.append(section);
  const loader = new DriveLoader(api, store);
  const role = store.get().session?.role ?? "viewer";
  let charts: LineChart[] = [];
  let shown: unknown[] = [];
  let listed: unknown[] = [];
  let drawnWidth = 0;
  const width = () => Math.max(200, plots.clientWidth || section.clientWidth - 24);
  const chart = (holder: HTMLElement, spec: Parameters<typeof lineChart>[1], clock: boolean) =>
    charts.push(lineChart(holder, spec, width(), 140, clock ? () => playback.get().s : undefined));

  const render = () => {
    const d = store.get().view?.drives;
    if (!d) return;
    empty.hidden = d.list.length > 0;
    if (listed[0] !== d.list || listed[1] !== d.selected) list.replaceChildren(...[...d.list].reverse().map((x) => {
      const b = el("button", { type: "button", class: "row", "aria-pressed": String(x.id === d.selected) },
        el("strong", {}, x.name), el("br"), driveLine(x));
      b.addEventListener("click", () => loader.select(x.id));
      return el("li", {}, b);
    }));
    listed = [d.list, d.selected];
    const c = d.comparison;
    detail.hidden = !c;
    next.hidden = !c || !CREATES_PLANS.includes(role);
    const key = [c, d.slip];
    if (key.every((v, i) => v === shown[i])) return;
    shown = key;
    for (const x of charts) x.destroy();
    charts = [];
    if (c) {
      final.textContent = `Final position error ${finalText(c)}`;
      table.replaceChildren(el("thead", {}, el("tr", {}, el("th", {}, "residual"), el("th", {}, "RMS"), el("th", {}, "max"))),
        el("tbody", {}, ...summaryRows(c).map((r) => el("tr", {}, el("th", { scope: "row" }, r.label), el("td", {}, r.rms),
          el("td", {}, r.max)))));
      const residuals = residualPlots(c);
      for (const p of residuals) chart(plots, { ...p, xUnit: "m", include: [0] }, true);
      const absent = absentPlots(residuals);
      missing.textContent = absent.length ? `${absent.join(", ")}: not in this drive's telemetry.` : "";
    }
    const f = d.slip;
    slipText.textContent = f ? slipModelText(f) : "Loading the slip model…";
    if (f?.fitted) {
      const p = slipPlot(f);
      chart(slipHolder, { title: "Slip against slope along the heading", unit: "slip, 1", xUnit: "°", x: p.x, include: [0], series: [
        { label: "measured (mean)", colour: "#ffdc00", values: p.mean, points: true, width: 0 },
        { label: "± std", colour: "#ffdc00", values: p.low, dash: [4, 3], width: 1 },
        { label: "± std", colour: "#ffdc00", values: p.high, dash: [4, 3], width: 1, legend: false },
        { label: "fitted", colour: "#40c4ff", values: p.curve, width: 2 }] }, false);
    }
  };

  // The drive job of a sent plan: its progress until it ends (then the new drive arrives as an event).
  let followed: number | null = null;
  const showJob = (job: JobOut) => {
    progress.show(job);
    driving.textContent = ENDED.includes(job.state) ? (job.state === "done" ? "" : `The drive job ${job.state}.`)
      : `The rover is driving: ${Math.round(job.progress * 100)} %`;
  };
  const watchJob = () => {
    const plan = store.get().view?.plan;
    const id = plan?.status === "sent" ? plan.sent_job_id : null;
    if (id == null || id === followed) return;
    followed = id;
    void jobs.follow(id, showJob).catch(() => {});
  };
  next.addEventListener("click", async () => {
    const d = store.get().view?.drives, planId = store.get().view?.plan.id;
    if (!d?.selected || planId === undefined) return;
    next.disabled = true;
    try {
      const plan = await api.continueFrom(planId, d.selected);
      location.hash = `#/plans/${plan.id}`; // the app's router opens it
    } catch (e) {
      message.textContent = `Not continued: ${errorMessage(e)}`;
    }
    next.disabled = false;
  });
  const stopLoader = loader.start();
  const unsubscribe = store.subscribe(() => { render(); watchJob(); });
  const unsubscribeClock = playback.subscribe(() => { for (const x of charts) x.redraw(); });
  const observer = new ResizeObserver(() => {
    const w = width();
    if (w !== drawnWidth) { drawnWidth = w; for (const x of charts) x.resize(w); }
  });
  observer.observe(section);
  render();
  watchJob();
  return { dispose: () => { stopLoader(); unsubscribe(); unsubscribeClock(); observer.disconnect();
    for (const x of charts) x.destroy(); section.remove(); } };
}
