// The plan's toolbar: back to the list, the editing modes, undo and redo (also Ctrl+Z /
// Ctrl+Shift+Z, ⌘ on a Mac, except while typing, where the field's own undo applies).
import type { PlanContext } from "../state/context";
import type { Mode } from "../state/store";
import { el, Panel } from "../ui/dom";

export function mountToolbar(root: HTMLElement, { store, history }: PlanContext): Panel {
  const undoButton = el("button", { type: "button" }, "Undo");
  const redoButton = el("button", { type: "button" }, "Redo");
  const showHistory = () => {
    undoButton.disabled = !history.canUndo;
    redoButton.disabled = !history.canRedo;
  };
  undoButton.addEventListener("click", () => void history.undo());
  redoButton.addEventListener("click", () => void history.redo());
  const onKey = (e: KeyboardEvent) => {
    const typing = e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement;
    if (!(e.ctrlKey || e.metaKey) || typing || store.get().view?.editing) return;
    const key = e.key.toLowerCase();
    if (key === "z" && !e.shiftKey) { e.preventDefault(); void history.undo(); }
    else if ((key === "z" && e.shiftKey) || key === "y") { e.preventDefault(); void history.redo(); }
  };
  document.addEventListener("keydown", onKey);

  // A mode button toggles its mode; pressed again it goes back to panning.
  const modeButton = (label: string, mode: Mode) => {
    const b = el("button", { type: "button", "aria-pressed": "false" }, label);
    b.addEventListener("click", () => store.view({ mode: store.get().view!.mode === mode ? "pan" : mode }));
    return b;
  };
  const hazardMode = modeButton("Add hazard", "hazard");
  const waypointMode = modeButton("Add waypoints", "waypoint");
  const toolbar = el("div", { class: "toolbar", role: "toolbar", "aria-label": "Plan tools" },
    el("a", { href: "#/" }, "All plans"), hazardMode, waypointMode, undoButton, redoButton);
  root.append(toolbar);

  const showMode = () => {
    const mode = store.get().view?.mode;
    hazardMode.setAttribute("aria-pressed", String(mode === "hazard"));
    waypointMode.setAttribute("aria-pressed", String(mode === "waypoint"));
  };
  const unsubscribeStore = store.subscribe(showMode);
  const unsubscribeHistory = history.subscribe(showHistory);
  showMode();
  showHistory();
  return {
    dispose: () => {
      unsubscribeStore();
      unsubscribeHistory();
      document.removeEventListener("keydown", onKey);
      toolbar.remove();
    },
  };
}
