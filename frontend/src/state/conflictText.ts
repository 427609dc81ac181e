// The words of the conflict dialog (panels/conflictDialog.ts): its title and the lines that describe
// each version of the object both users changed. Pure, so that they are tested alone.
import type { Hazard, HazardIn, Plan, Waypoint } from "../api/client";
import type { Conflict } from "./conflicts";

// What was changed, as the dialog's title names it.
const NAMES: Record<string, string> = { hazard: "this hazard", waypoints: "the waypoints", settings: "the settings",
  plan: "the plan's name and rover" };

/** The dialog's title: who changed what while the user edited it. */
export function titleOf(c: Pick<Conflict, "what" | "changedBy">): string {
  return `${c.changedBy ?? "Someone"} changed ${NAMES[c.what] ?? `the ${c.what}`} while you edited it`;
}

const metres = (v: number | null | undefined) => (v === null || v === undefined ? "terrain" : `${v.toFixed(2)} m`);

/** The lines that say what a version of ``what`` is. */
export function describe(what: string, value: unknown): string[] {
  if (value === null || value === undefined) return what === "hazard" ? ["deleted"] : ["(nothing)"];
  if (what === "hazard") {
    const h = value as HazardIn | Hazard;
    return [`centre ${h.x.toFixed(2)}, ${h.y.toFixed(2)}`, `height ${metres(h.z)}`, `radius ${metres(h.radius)}`,
      `comment ${h.comment ? `“${h.comment}”` : "none"}`];
  }
  if (what === "waypoints") {
    const list = (value as { waypoints: Waypoint[] }).waypoints;
    const shown = list.slice(0, 6).map((w, i) => `${i + 1}: ${w.x.toFixed(1)}, ${w.y.toFixed(1)}`);
    return [`${list.length} waypoint${list.length === 1 ? "" : "s"}`, ...shown, ...(list.length > 6 ? ["…"] : [])];
  }
  const p = value as Partial<Plan> & { settings?: Plan["settings"] };
  const lines: string[] = [];
  if (p.name !== undefined) lines.push(`name ${p.name}`);
  if (p.rover !== undefined) lines.push(`rover ${typeof p.rover === "string" ? p.rover : p.rover.key}`);
  if (p.settings) {
    const s = p.settings;
    lines.push(`step ${s.step} m`, `safe distance ${s.safe_distance} m`, `collision distance ${s.collision_distance} m`,
      `poses ${s.mode}`);
  }
  return lines;
}
