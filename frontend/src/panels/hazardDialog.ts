// The seed's hazard window: centre, height, radius and comment; Save, Cancel, Delete.
import { ApiError, errorMessage, HazardIn } from "../api/client";
import { addHazard, deleteHazard, editHazard, hazardIn } from "../state/commands";
import { EditAgain, KeptTheirs } from "../state/conflicts";
import type { PlanContext } from "../state/context";
import { heightAt, heightAtPoint } from "../state/heights";
import type { PlanView } from "../state/store";
import { el, field, Panel, readNumbers } from "../ui/dom";

export function mountHazardDialog(root: HTMLElement, ctx: PlanContext): Panel {
  const { api, store, history } = ctx;
  const inputs = {
    x: el("input", { type: "number", step: "any" }),
    y: el("input", { type: "number", step: "any" }),
    z: el("input", { type: "number", step: "any" }),
    radius: el("input", { type: "number", step: "any" }),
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
  let shownFor: unknown = null;

  const close = () => store.view({ editing: null });
  const clearErrors = () => Object.values(fields).forEach((f) => (f.error.textContent = ""));

  function read(): HazardIn | null {
    clearErrors();
    const numbers = readNumbers(inputs, fields, ["x", "y", "radius"] as const);
    let ok = numbers !== null;
    if (numbers && numbers.radius <= 0) { fields.radius.error.textContent = "must be greater than 0"; ok = false; }
    const z = inputs.z.value.trim() === "" ? null : Number(inputs.z.value);
    if (z !== null && !Number.isFinite(z)) { fields.z.error.textContent = "a number, or empty for the terrain height"; ok = false; }
    const editing = store.get().view?.editing;
    // A suggestion keeps its provenance when accepted, edited or not; so does an edited auto hazard.
    const source = editing?.suggestion || editing?.hazard?.source === "auto" ? "auto" : "manual";
    return ok && numbers ? { ...numbers, z, comment: inputs.comment.value, source } : null;
  }

  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    const value = read();
    const editing = store.get().view?.editing;
    if (!value || !editing) return;
    try {
      const h = editing.hazard;
      await history.run(h ? editHazard(ctx, h.id, value, hazardIn(h), h.version) : addHazard(ctx, value));
      const accepted = editing.suggestion;
      if (accepted) store.view({ suggestions: store.get().view!.suggestions.filter((s) => s !== accepted) });
      close();
    } catch (e) {
      if (e instanceof EditAgain) return; // the window shows the user's edit again, on the colleague's hazard
      if (e instanceof KeptTheirs) { close(); return; } // the user chose the colleague's hazard over this edit
      const key = e instanceof ApiError && e.field && e.field in fields ? (e.field as keyof typeof fields) : "comment";
      fields[key].error.textContent = errorMessage(e);
    }
  });
  cancel.addEventListener("click", close);
  remove.addEventListener("click", async () => {
    const h = store.get().view?.editing?.hazard;
    if (h) await history.run(deleteHazard(ctx, h.id, hazardIn(h), h.version)).catch(() => {}); // shown by the history
    close();
  });
  dialog.addEventListener("close", () => { if (store.get().view?.editing) close(); });

  let zTouched = false;
  inputs.z.addEventListener("input", () => { zTouched = true; });
  const untouched = (editing: unknown) => store.get().view?.editing === editing && !zTouched && inputs.z.value === "";
  let fromGrid = false; // the server has no point query: the decimated heights answer, once they arrive
  // A new hazard's height is the terrain's at the clicked centre, at the DEM's full resolution (the
  // point query; a decimated grid would give the average of a hillside, not the top of the rock).
  const prefill = (editing: NonNullable<PlanView["editing"]>) => {
    const grid = (x: number, y: number) => { fromGrid = true; return heightAt(store.get().view?.heights ?? null, x, y); };
    fromGrid = false;
    void heightAtPoint((x, y) => api.height(store.get().view!.terrain.id, x, y), grid, editing.x, editing.y).then((z) => {
      if (z !== null && untouched(editing)) inputs.z.value = z.toFixed(2);
    });
  };
  const unsubscribe = store.subscribe((state) => {
    const editing = state.view?.editing ?? null;
    if (editing && editing === shownFor && !editing.hazard && !editing.suggestion && fromGrid && untouched(editing)) {
      // The heights arrived after the window opened: pre-fill the height now, as it would have been.
      const z = heightAt(state.view!.heights, editing.x, editing.y);
      if (z !== null) inputs.z.value = z.toFixed(2);
    }
    if (editing === shownFor) return;
    zTouched = false;
    shownFor = editing;
    if (!editing) { if (dialog.open) dialog.close(); return; }
    clearErrors();
    const h = editing.draft ?? editing.hazard;
    inputs.x.value = editing.x.toFixed(2);
    inputs.y.value = editing.y.toFixed(2);
    const s = editing.suggestion;
    const z = h ? h.z : s ? s.z : null;
    inputs.z.value = z === null || z === undefined ? "" : z.toFixed(2);
    if (!h && (!s || s.z === null)) prefill(editing);
    inputs.radius.value = h ? String(h.radius) : s ? s.radius.toFixed(2) : "1.0";
    inputs.comment.value = h ? h.comment : s ? s.comment : "";
    remove.hidden = !h;
    if (!dialog.open) dialog.showModal();
    inputs.radius.focus();
  });
  return { dispose: () => { unsubscribe(); dialog.remove(); } };
}
