// "Import a plan": a plan file exported from this or another wits server (plan.json) becomes a new
// plan on the same terrain. A refused file lists every bad entry with its line number.
import { ApiError, Plan } from "../api/client";
import type { AppContext } from "../state/context";
import { badRows, el, field, Panel } from "../ui/dom";

export function mountPlanImport(root: HTMLElement, { api }: AppContext, onImported: (plan: Plan) => void): Panel {
  const file = el("input", { type: "file", accept: ".json,application/json" });
  const f = field("Plan file (JSON)", file);
  const status = el("p", { role: "status" });
  const rows = el("ul", { class: "rows bad-rows", "aria-label": "Bad entries" });
  const section = el("section", { "aria-label": "Import a plan", class: "card" }, el("h2", {}, "Import a plan"),
    f.row, status, rows);
  root.append(section);

  file.addEventListener("change", async () => {
    const chosen = file.files?.[0];
    if (!chosen) return;
    f.error.textContent = status.textContent = "";
    rows.replaceChildren();
    try {
      let document: unknown;
      try {
        document = JSON.parse(await chosen.text());
      } catch {
        f.error.textContent = `${chosen.name} is not JSON`;
        return;
      }
      const plan = await api.importPlan(document);
      status.textContent = `Imported “${plan.name}”.`;
      onImported(plan);
    } catch (e) {
      f.error.textContent = e instanceof ApiError ? e.message : "the server cannot be reached";
      if (e instanceof ApiError) {
        rows.replaceChildren(...badRows(e.rows));
      }
    } finally {
      file.value = "";
    }
  });
  return { dispose: () => section.remove() };
}
