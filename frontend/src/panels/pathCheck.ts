// The "Path check" region: totals per class, the risky and collision spans with their nearest
// hazard, and the pose-limit violations; a row moves playback to that place on the path.
import type { Simulation } from "../api/client";
import type { PlanContext } from "../state/context";
import { CLASS_COLOURS } from "../ui/colours";
import { el, Panel } from "../ui/dom";

const FLAG_NAMES: Record<string, string> = {
  off_terrain: "off the terrain", unreachable: "unreachable", tilt: "tilt", rocker: "rocker", bogie: "bogie",
  clearance: "belly clearance", wheel_step: "wheel step",
};

function nearestHazard(sim: Simulation, start: number, end: number): string {
  const s = sim.samples!.s as number[], margin = sim.samples!.margin_m as (number | null)[];
  const which = sim.samples!.nearest_hazard as number[];
  let best = -1, bestMargin = Infinity;
  for (let i = 0; i < s.length; i++) {
    const m = margin[i];
    if (s[i] >= start && s[i] <= end && m !== null && m < bestMargin) { bestMargin = m; best = which[i]; }
  }
  const h = best >= 0 ? sim.hazards[best] : undefined;
  return h ? `${h.comment || "hazard"} (margin ${bestMargin.toFixed(2)} m)` : "";
}

export function mountPathCheck(root: HTMLElement, { store, playback }: PlanContext): Panel {
  // Why the last edit was not saved (state/store.ts ``problem``), next to what it would have changed.
  const problem = el("p", { role: "alert", class: "problem" });
  const totals = el("p", {});
  const legend = el("ul", { class: "legend", "aria-label": "Legend" },
    ...(["safe", "risky", "collision"] as const).map((c) =>
      el("li", {}, el("span", { class: "swatch", style: `background:${CLASS_COLOURS[c]}` }), c)));
  const spans = el("ul", { class: "rows", "aria-label": "Risky and collision spans" });
  const violations = el("ul", { class: "rows", "aria-label": "Pose-limit violations" });
  const turns = el("ul", { class: "rows", "aria-label": "Turns in place" });
  const section = el("section", { "aria-label": "Path check", class: "card check" }, el("h3", {}, "Path check"),
    problem, totals, legend, spans, turns, violations);
  root.append(section);
  let shown: Simulation | null | undefined;

  const row = (text: string, s: number) => {
    const button = el("button", { type: "button", class: "row" }, text);
    button.addEventListener("click", () => playback.seek(s));
    return el("li", {}, button);
  };

  const render = (sim: Simulation | null) => {
    if (sim === shown) return;
    shown = sim;
    const s = sim?.summary;
    totals.textContent = s
      ? `${s.length_m.toFixed(1)} m: safe ${s.safe_m.toFixed(1)} m, risky ${s.risky_m.toFixed(1)} m, collision ${s.collision_m.toFixed(1)} m`
      : "click at least two waypoints";
    if (!sim?.samples) { spans.replaceChildren(); violations.replaceChildren(); turns.replaceChildren(); return; }
    // Only the turns that need attention: a sweep into a hazard's margin or past a limit.
    turns.replaceChildren(...(sim.turns ?? []).filter((t) => t.class !== "safe" || t.flags.length).map((t) => {
      const h = t.nearest_hazard >= 0 ? sim.hazards[t.nearest_hazard] : undefined;
      const why = [t.class !== "safe" ? `${t.class}${h ? ` ${h.comment || "hazard"}` : ""} (margin ${t.margin_m?.toFixed(2) ?? "—"} m)` : "",
        ...t.flags.map((f) => FLAG_NAMES[f] ?? f)].filter(Boolean).join(", ");
      return row(`turn at waypoint ${t.waypoint + 1} (${t.angle_deg > 0 ? "+" : ""}${t.angle_deg.toFixed(0)}°) at ${t.s.toFixed(1)} m: ${why}`, t.s);
    }));
    spans.replaceChildren(...sim.segments.filter((g) => g.class !== "safe").map((g) =>
      row(`${g.class} ${g.start_s.toFixed(1)}–${g.end_s.toFixed(1)} m ${nearestHazard(sim, g.start_s, g.end_s)}`,
        (g.start_s + g.end_s) / 2)));
    violations.replaceChildren(...sim.violations.map((v) =>
      row(`${FLAG_NAMES[v.flag] ?? v.flag} ${v.start_s.toFixed(1)}–${v.end_s.toFixed(1)} m`, (v.start_s + v.end_s) / 2)));
  };
  const update = () => {
    const view = store.get().view;
    if (problem.textContent !== (view?.problem ?? "")) problem.textContent = view?.problem ?? "";
    render(view?.simulation ?? null);
  };
  update();
  const unsubscribe = store.subscribe(update);
  return { dispose: () => { unsubscribe(); section.remove(); } };
}
