// The plan's settings: safe and collision distance, step, rover preset, solver mode.
import { ApiError, errorMessage } from "../api/client";
import { editSettings } from "../state/commands";
import { KeptTheirs } from "../state/conflicts";
import type { PlanContext } from "../state/context";
import { el, field, Panel, readNumbers } from "../ui/dom";

export function mountSettings(root: HTMLElement, ctx: PlanContext): Panel {
  const { api, store, history } = ctx;
  const inputs = {
    safe_distance: el("input", { type: "number", step: "any" }),
    collision_distance: el("input", { type: "number", step: "any" }),
    step: el("input", { type: "number", step: "any" }),
  };
  const rover = el("select", {});
  const mode = el("select", {}, el("option", { value: "small_angle" }, "small angle (seed)"),
    el("option", { value: "exact" }, "exact"));
  const fields = {
    safe_distance: field("Safe distance (m)", inputs.safe_distance),
    collision_distance: field("Collision distance (m)", inputs.collision_distance),
    step: field("Step (m)", inputs.step),
    rover: field("Rover preset", rover),
    mode: field("Solver", mode),
  };
  fields.rover.row.classList.add("stacked"); // a preset's name is longer than the other fields' values
  const apply = el("button", { type: "submit" }, "Apply settings");
  const form = el("form", { class: "card", "aria-label": "Settings", novalidate: "" }, el("h3", {}, "Settings"),
    ...Object.values(fields).map((f) => f.row), apply);
  root.append(form);

  const show = () => {
    const plan = store.get().view?.plan;
    if (!plan) return;
    inputs.safe_distance.value = String(plan.settings.safe_distance);
    inputs.collision_distance.value = String(plan.settings.collision_distance);
    inputs.step.value = String(plan.settings.step);
    rover.value = typeof plan.rover === "string" ? plan.rover : plan.rover.key;
    mode.value = plan.settings.mode;
  };
  void api.rovers().then((list) => {
    rover.replaceChildren(...list.map((r) => el("option", { value: r.key, title: r.key }, r.name)));
    show();
  });

  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    Object.values(fields).forEach((f) => (f.error.textContent = ""));
    const numbers = readNumbers(inputs, fields, ["safe_distance", "collision_distance", "step"] as const);
    if (!numbers) return;
    let ok = true;
    if (ok && numbers.step <= 0) { fields.step.error.textContent = "must be greater than 0"; ok = false; }
    if (ok && numbers.safe_distance <= numbers.collision_distance) {
      fields.safe_distance.error.textContent = "must be greater than the collision distance";
      ok = false;
    }
    if (!ok) return;
    try {
      await history.run(editSettings(ctx, {
        // The settings this form does not show (start_heading_deg) are sent back as they are, not dropped.
        settings: { ...store.get().view?.plan.settings, ...numbers, mode: mode.value as "small_angle" | "exact" },
        rover: rover.value }));
    } catch (e) {
      if (e instanceof KeptTheirs) return; // the colleague's settings are shown
      const key = e instanceof ApiError && e.field ? (e.field.split(".").pop() as keyof typeof fields) : "step";
      (fields[key] ?? fields.step).error.textContent = errorMessage(e);
    }
  });
  let shownPlan: unknown = null;
  const unsubscribe = store.subscribe((state) => {
    if (state.view && state.view.plan !== shownPlan) { shownPlan = state.view.plan; show(); }
  });
  return { dispose: () => { unsubscribe(); form.remove(); } };
}
