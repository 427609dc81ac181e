// Other people's changes, as they arrive on the plan's event stream (api/live.ts): each event says
// what it changed, and only that is fetched again; an event about a revision the view already has
// (our own edit, echoed) changes nothing.
import type { PlanEvent } from "../api/live";
import type { AppContext } from "./context";
import { type Changed, HAZARDS, NOT_HAZARDS, refresh } from "./planWrites";

/** What an event of ``kind`` can have changed besides the simulation. */
export function changedBy(kind: string): Changed {
  // An unknown kind (a newer server) may have changed anything: fetch the hazards too.
  return kind === "waypoints_set" || kind === "plan_updated" ? NOT_HAZARDS : HAZARDS;
}

export function applyEvent({ api, store }: AppContext, event: PlanEvent): Promise<void> {
  const view = store.get().view;
  if (!view || event.revision <= view.revision) return Promise.resolve();
  if (event.kind === "waypoints_set") store.view({ waypoints: event.payload.waypoints as { x: number; y: number }[] });
  const plan = event.kind === "plan_updated" ? api.plan(view.plan.id).then((plan) => store.view({ plan })) : null;
  return Promise.all([plan, refresh(api, store, changedBy(event.kind))]).then(() => {});
}
