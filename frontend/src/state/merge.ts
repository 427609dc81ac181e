// Changes arrive from two sides, this user's write answers and the plan's event stream (everyone's
// changes, this user's included, in revision order). Each part carries the revision of its last change
// (its version), so applying one twice, or an older one after a newer, changes nothing.
import type { Hazard, Plan, Waypoint } from "../api/client";
import type { PlanView } from "./store";

/** ``hazards`` with ``h`` in it, unless they already hold a newer version of it (ordered by id, as the server's). */
export function upsertHazard(hazards: Hazard[], h: Hazard): Hazard[] {
  const i = hazards.findIndex((x) => x.id === h.id);
  if (i < 0) return [...hazards, h].sort((a, b) => a.id - b.id);
  if (hazards[i].version > h.version) return hazards;
  return hazards.map((x, k) => (k === i ? h : x));
}

export function removeHazard(hazards: Hazard[], id: number): Hazard[] {
  return hazards.some((h) => h.id === id) ? hazards.filter((h) => h.id !== id) : hazards;
}

/** The waypoints of ``version``, unless the view shows a newer list already. */
export function newerWaypoints(view: PlanView, waypoints: Waypoint[], version: number): Partial<PlanView> {
  return version >= view.waypointsVersion ? { waypoints, waypointsVersion: version } : {};
}

/** ``plan`` unless the view's is newer. */
export function newerPlan(view: PlanView, plan: Plan): Partial<PlanView> {
  return plan.revision >= view.plan.revision ? { plan } : {};
}

/** The newest revision seen: a write's answer or an event never moves it back. */
export const seen = (view: PlanView, revision: number): Partial<PlanView> => ({ revision: Math.max(view.revision, revision) });
