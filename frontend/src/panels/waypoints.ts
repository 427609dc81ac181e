// The "Waypoints" panel: the ordered list with editable coordinates; edits go through commands.
import { editWaypoints } from "../state/commands";
import type { PlanContext } from "../state/context";
import type { Point } from "../state/geometry";
import { el, Panel } from "../ui/dom";

export function mountWaypoints(root: HTMLElement, ctx: PlanContext): Panel {
  const { store, history } = ctx;
  const list = el("ol", { class: "waypoints" });
  const section = el("section", { "aria-label": "Waypoints", class: "card" }, el("h3", {}, "Waypoints"), list);
  root.append(section);
  let shown = "";

  const coordinate = (i: number, axis: "x" | "y", value: number) => {
    const input = el("input", { type: "number", step: "any", "aria-label": `Waypoint ${i + 1} ${axis.toUpperCase()} (m)` });
    input.value = value.toFixed(2);
    input.addEventListener("change", () => {
      const v = Number(input.value);
      if (input.value.trim() === "" || !Number.isFinite(v)) {
        input.setAttribute("aria-invalid", "true");
        return;
      }
      input.removeAttribute("aria-invalid");
      void history.run(editWaypoints(ctx, (current) =>
        current.map((w, k) => (k === i ? { ...w, [axis]: v } : w))));
    });
    return input;
  };

  const render = (waypoints: Point[]) => {
    const key = JSON.stringify(waypoints);
    if (key === shown) return;  // keep focus and half-typed values while nothing changed
    shown = key;
    list.replaceChildren(...waypoints.map((w, i) => {
      const remove = el("button", { type: "button", class: "secondary", "aria-label": `Delete waypoint ${i + 1}` }, "×");
      remove.addEventListener("click", () =>
        void history.run(editWaypoints(ctx, (current) => current.filter((_, k) => k !== i))));
      return el("li", {}, coordinate(i, "x", w.x), coordinate(i, "y", w.y), remove);
    }));
  };
  render(store.get().view?.waypoints ?? []);
  const unsubscribe = store.subscribe((state) => { if (state.view) render(state.view.waypoints); });
  return { dispose: () => { unsubscribe(); section.remove(); } };
}
