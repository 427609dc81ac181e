// The seed's hazard window: centre, height, radius and comment; Save, Cancel, Delete. Its rules
// (what it shows, how it reads, the height pre-fill) are state/hazardForm.ts; this is their wiring.
import { addHazard, deleteHazard, editHazard, hazardIn } from "../state/commands";
import type { PlanContext } from "../state/context";
import { afterFailedSave, HAZARD_FIELDS, HeightPrefill, readHazard, shownFor, type HazardTexts } from "../state/hazardForm";
import { el, field, Panel } from "../ui/dom";

export function mountHazardDialog(root: HTMLElement, ctx: PlanContext): Panel {
  const { api, store, history } = ctx;
  const inputs = {
    x: el("input", { type: "number", step: "any" }), y: el("input", { type: "number", step: "any" }),
    z: el("input", { type: "number", step: "any" }), radius: el("input", { type: "number", step: "any" }),
    comment: el("input", { type: "text", maxlength: "2000" }),
  };
  const fields = {
    x: field("X (m)", inputs.x), y: field("Y (m)", inputs.y), z: field("Height (m)", inputs.z),
    radius: field("Radius (m)", inputs.radius), comment: field("Comment", inputs.comment),
  };
  const save = el("button", { type: "submit" }, "Save");
  const cancel = el("button", { type: "button", class: "secondary" }, "Cancel");
  const remove = el("button", { type: "button", class: "danger" }, "Delete");
  const form = el("form", { method: "dialog", novalidate: "" }, el("h2", {}, "Hazard"), ...Object.values(fields).map((f) => f.row),
    el("div", { class: "buttons" }, save, cancel, remove));
  const dialog = el("dialog", { "aria-label": "Hazard" }, form);
  root.append(dialog);
  const height = new HeightPrefill();
  const editing = () => store.get().view?.editing ?? null;
  const close = () => store.view({ editing: null });
  const showErrors = (errors: Partial<Record<keyof HazardTexts, string>>) =>
    HAZARD_FIELDS.forEach((k) => (fields[k].error.textContent = errors[k] ?? ""));
  const texts = () => Object.fromEntries(HAZARD_FIELDS.map((k) => [k, inputs[k].value])) as HazardTexts;

  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    const read = readHazard(texts(), editing());
    showErrors("errors" in read ? read.errors : {});
    const shown = editing();
    if ("errors" in read || !shown) return;
    try {
      const h = shown.hazard;
      await history.run(h ? editHazard(ctx, h.id, read.value, hazardIn(h), h.version) : addHazard(ctx, read.value));
      const accepted = shown.suggestion;
      if (accepted) store.view({ suggestions: store.get().view!.suggestions.filter((s) => s !== accepted) });
      close();
    } catch (e) {
      const next = afterFailedSave(e);
      if (next === "close") close();
      else if (next !== "stay") fields[next.field].error.textContent = next.message;
    }
  });
  cancel.addEventListener("click", close);
  remove.addEventListener("click", async () => {
    const h = editing()?.hazard;
    if (h) await history.run(deleteHazard(ctx, h.id, hazardIn(h), h.version)).catch(() => {}); // shown by the history
    close();
  });
  dialog.addEventListener("close", () => { if (editing()) close(); });
  inputs.z.addEventListener("input", () => height.type());

  const unsubscribe = store.subscribe((state) => {
    const now = state.view?.editing ?? null;
    const late = height.fromHeights(now, state.view?.heights ?? null, inputs.z.value);
    if (late !== null) inputs.z.value = late.toFixed(2); // the heights arrived after the window opened
    if (!height.show(now)) return;
    if (!now) { if (dialog.open) dialog.close(); return; }
    showErrors({});
    const shown = shownFor(now);
    for (const k of HAZARD_FIELDS) inputs[k].value = shown.texts[k];
    if (shown.lookUpHeight) {
      void height.lookUp(now, (x, y) => api.height(state.view!.terrain.id, x, y), () => store.get().view?.heights ?? null)
        .then((z) => { if (z !== null && height.mayFill(now, inputs.z.value)) inputs.z.value = z.toFixed(2); });
    }
    remove.hidden = !shown.deletable;
    if (!dialog.open) dialog.showModal();
    inputs.radius.focus();
  });
  return { dispose: () => { unsubscribe(); dialog.remove(); } };
}
