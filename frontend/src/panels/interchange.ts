// "Import and export": download the plan and its parts in the formats other tools read, and add
// hazards or replace waypoints from a CSV or GeoJSON file. A refused file lists every bad row with
// its line number, and nothing of it is imported.
import { ApiError } from "../api/client";
import { importHazards, importWaypoints } from "../state/commands";
import { KeptTheirs } from "../state/conflicts";
import type { PlanContext } from "../state/context";
import { badRows, el, field, Panel } from "../ui/dom";

const EXPORTS = [
  ["plan.json", "Plan (JSON)"], ["hazards.geojson", "Hazards (GeoJSON)"], ["hazards.csv", "Hazards (CSV)"],
  ["waypoints.geojson", "Waypoints (GeoJSON)"], ["waypoints.csv", "Waypoints (CSV)"], ["poses.csv", "Poses (CSV)"],
  ["path.geojson", "Path with classes (GeoJSON)"], ["path.kml", "Path with classes (KML)"],
] as const;

export function mountInterchange(root: HTMLElement, ctx: PlanContext): Panel {
  const { api, store, history } = ctx;
  const planId = store.get().view!.plan.id;
  const links = el("ul", { class: "exports", "aria-label": "Downloads" }, ...EXPORTS.map(([name, label]) =>
    el("li", {}, el("a", { href: api.exportUrl(planId, name), download: `plan-${planId}-${name}` }, label))));
  const hazardsFile = el("input", { type: "file", accept: ".csv,.geojson,.json,text/csv,application/geo+json" });
  const waypointsFile = el("input", { type: "file", accept: ".csv,.geojson,.json,text/csv,application/geo+json" });
  const hazardsField = field("Import hazards (CSV or GeoJSON)", hazardsFile);
  const waypointsField = field("Import waypoints (CSV or GeoJSON)", waypointsFile);
  const status = el("p", { role: "status" });
  const rows = el("ul", { class: "rows bad-rows", "aria-label": "Bad rows" });
  const section = el("section", { "aria-label": "Import and export", class: "card" }, el("h3", {}, "Import and export"),
    links, hazardsField.row, waypointsField.row, status, rows);
  root.append(section);

  const run = async (input: HTMLInputElement, f: { error: HTMLElement }, what: "hazards" | "waypoints") => {
    const file = input.files?.[0];
    if (!file) return;
    f.error.textContent = "";
    status.textContent = "";
    rows.replaceChildren();
    const done = (count: number) => { status.textContent = `${count} ${what} imported from ${file.name}.`; };
    const command = what === "hazards" ? importHazards(ctx, file, done) : importWaypoints(ctx, file, done);
    try {
      await history.run(command);
    } catch (e) {
      if (e instanceof KeptTheirs) return; // the colleague's waypoints are shown
      f.error.textContent = e instanceof ApiError ? e.message : "the server cannot be reached";
      if (e instanceof ApiError) {
        rows.replaceChildren(...badRows(e.rows));
      }
    } finally {
      input.value = ""; // the same file can be chosen again after fixing it
    }
  };
  hazardsFile.addEventListener("change", () => void run(hazardsFile, hazardsField, "hazards"));
  waypointsFile.addEventListener("change", () => void run(waypointsFile, waypointsField, "waypoints"));
  return { dispose: () => section.remove() };
}
