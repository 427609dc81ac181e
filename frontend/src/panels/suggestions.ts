// "Suggested hazards": the terrain's own hazard suggestions (steps, slopes, rough ground, rocks),
// shown dashed on the map until a person accepts (as an ordinary hazard marked auto), edits or
// rejects each one. The thresholds start from the rover's limits and can be changed here.
import { ApiError, type Schemas, Suggestion } from "../api/client";
import { addHazard } from "../state/commands";
import type { PlanContext } from "../state/context";
import { JobEnded } from "../state/jobs";
import { el, field, jobProgress, Panel } from "../ui/dom";

const THRESHOLDS = [["step_m", "Step (m)"], ["slope_deg", "Slope (°)"], ["roughness_m", "Roughness (m)"],
  ["rock_fraction", "Rock (× wheel Ø)"]] as const;

export function mountSuggestions(root: HTMLElement, ctx: PlanContext): Panel {
  const { store, history } = ctx;
  const inputs = Object.fromEntries(THRESHOLDS.map(([key]) =>
    [key, el("input", { type: "number", step: "any", min: "0" })])) as Record<string, HTMLInputElement>;
  const fields = THRESHOLDS.map(([key, label]) => ({ key, ...field(label, inputs[key]) }));
  const detect = el("button", { type: "button" }, "Detect hazards");
  const acceptAll = el("button", { type: "button", class: "secondary" }, "Accept all");
  const status = el("p", { role: "status" });
  const progress = jobProgress("Detection progress", (id) => void ctx.jobs.cancel(id));
  const list = el("ul", { class: "rows", "aria-label": "Suggestions" });
  const section = el("section", { "aria-label": "Suggested hazards", class: "card" }, el("h3", {}, "Suggested hazards"),
    ...fields.map((f) => f.row), el("div", { class: "buttons" }, detect, acceptAll), progress.row, status, list);
  root.append(section);
  let shown: Suggestion[] | null = null;

  detect.addEventListener("click", async () => {
    const view = store.get().view;
    if (!view) return;
    const thresholds: Record<string, number> = {};
    for (const f of fields) {
      f.error.textContent = "";
      const text = inputs[f.key].value.trim();
      if (text === "") continue; // empty: the default from the rover's limits
      const v = Number(text);
      if (!Number.isFinite(v) || v <= 0) { f.error.textContent = "a positive number, or empty for the rover's default"; return; }
      thresholds[f.key] = v;
    }
    detect.disabled = true;
    status.textContent = "Looking at the terrain…";
    try {
      // A job on the server: a whole mission DEM takes long (a progress bar and Cancel meanwhile).
      const r = await ctx.jobs.run({ kind: "detect", plan_id: view.plan.id, ...thresholds },
        (job) => progress.show(job)) as Schemas["DetectOut"];
      for (const f of fields) if (inputs[f.key].value.trim() === "" && r.thresholds[f.key] !== undefined) {
        inputs[f.key].placeholder = String(Number(r.thresholds[f.key].toPrecision(3)));
      }
      store.view({ suggestions: r.suggestions });
      status.textContent = r.suggestions.length ? `${r.suggestions.length} suggested` : "Nothing found above the thresholds.";
    } catch (e) {
      const target = e instanceof ApiError ? fields.find((f) => f.key === e.field) : undefined;
      if (target) target.error.textContent = (e as ApiError).message;
      status.textContent = e instanceof JobEnded ? (e.job.state === "cancelled" ? "Detection cancelled." : e.message)
        : e instanceof ApiError ? (target ? "" : e.message) : "the server cannot be reached";
    } finally {
      progress.show(null);
      detect.disabled = false;
    }
  });

  const accept = async (s: Suggestion) => {
    await history.run(addHazard(ctx, { x: s.x, y: s.y, z: s.z, radius: s.radius, comment: s.comment, source: "auto" }));
    store.view({ suggestions: store.get().view!.suggestions.filter((t) => t !== s) });
  };
  const reject = (s: Suggestion) => store.view({ suggestions: store.get().view!.suggestions.filter((t) => t !== s) });
  acceptAll.addEventListener("click", async () => {
    for (const s of [...(store.get().view?.suggestions ?? [])]) await accept(s);
  });

  const render = (suggestions: Suggestion[]) => {
    if (suggestions === shown) return;
    shown = suggestions;
    acceptAll.disabled = suggestions.length === 0;
    list.replaceChildren(...suggestions.map((s, i) => {
      const name = `suggestion ${i + 1}: ${s.comment}`;
      const ok = el("button", { type: "button", "aria-label": `Accept ${name}` }, "Accept");
      const edit = el("button", { type: "button", class: "secondary", "aria-label": `Edit ${name}` }, "Edit");
      const no = el("button", { type: "button", class: "secondary", "aria-label": `Reject ${name}` }, "Reject");
      ok.addEventListener("click", () => void accept(s));
      edit.addEventListener("click", () => store.view({ editing: { hazard: null, x: s.x, y: s.y, suggestion: s } }));
      no.addEventListener("click", () => reject(s));
      return el("li", { class: "suggestion" }, `${s.comment} at (${s.x.toFixed(1)}, ${s.y.toFixed(1)}), r ${s.radius.toFixed(2)} m `,
        ok, edit, no);
    }));
  };
  render(store.get().view?.suggestions ?? []);
  const unsubscribe = store.subscribe((state) => { if (state.view) render(state.view.suggestions); });
  return { dispose: () => { unsubscribe(); section.remove(); } };
}
