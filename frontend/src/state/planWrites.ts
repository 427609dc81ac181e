// The one way a change reaches the server: based on the open plan's revision (sent as If-Match by
// api/), taking the revision it answers, then fetching again only what the change can have altered.
// The simulation always follows (any change moves it); the hazard list only when hazards changed,
// the waypoints and the plan never (the writer knows them, or the answer carries them). Other
// people's changes, as they arrive on the plan's event stream (api/live.ts), are fetched the same
// way: each event says what it changed; one about a revision the view already has changes nothing.
import type { Api, Waypoint } from "../api/client";
import type { PlanEvent } from "../api/live";
import type { AppContext } from "./context";
import type { PlanView, Store } from "./store";

/** What a change altered besides the simulation, so that only that is fetched again. */
export interface Changed {
  hazards: boolean;
}

export const HAZARDS: Changed = { hazards: true };
export const NOT_HAZARDS: Changed = { hazards: false };
/** One of several writes in a row: the caller refreshes once, after the last. */
export const LATER = null;

/**
 * Send one change: ``send`` gets the plan id and the revision it is based on; ``shown`` is what the
 * store shows once it is saved (e.g. the new waypoints, or the plan the server answers).
 */
export async function write<T extends { revision: number }>({ api, store }: AppContext, changed: Changed | null,
  send: (planId: number, revision: number) => Promise<T>, shown: (answer: T) => Partial<PlanView> = () => ({})): Promise<T> {
  const view = store.get().view;
  if (!view) throw new Error("no plan is open");
  const answer = await send(view.plan.id, view.revision);
  store.view({ ...shown(answer), revision: answer.revision });
  if (changed) await refresh(api, store, changed);
  return answer;
}

/** Fetch what a change affects: the plan's simulation at the new revision, and its hazards if asked. */
export async function refresh(api: Api, store: Store, changed: Changed = HAZARDS): Promise<void> {
  const view = store.get().view;
  if (!view) return;
  const id = view.plan.id;
  const [hazards, simulation] = await Promise.all([changed.hazards ? api.hazards(id) : null, api.simulation(id)]);
  // A slow answer about an older revision must not roll the view back.
  const now = store.get().view;
  // The plan's simulation always names its revision (only a draft's, POST /api/simulate, has none).
  const revision = simulation.revision ?? now?.revision ?? 0;
  if (!now || revision < now.revision) return;
  store.view({ ...(hazards ? { hazards } : {}), simulation, revision });
}

/** After a refused edit (e.g. made on a stale revision): load the whole plan as it is now (one request). */
export async function reload(api: Api, store: Store): Promise<void> {
  const view = store.get().view;
  if (!view) return;
  const state = await api.planState(view.plan.id);
  const now = store.get().view;
  if (!now || state.revision < now.revision) return;
  store.view({ plan: state.plan, hazards: state.hazards, waypoints: state.waypoints, simulation: state.simulation,
    revision: state.revision });
}

/** What an event of ``kind`` can have changed besides the simulation. */
export function changedBy(kind: string): Changed {
  // An unknown kind (a newer server) may have changed anything: fetch the hazards too.
  return kind === "waypoints_set" || kind === "plan_updated" ? NOT_HAZARDS : HAZARDS;
}

/** Someone else's change: the waypoints come with the event, the rest is fetched (only what changed). */
export function applyEvent({ api, store }: AppContext, event: PlanEvent): Promise<void> {
  const view = store.get().view;
  if (!view || event.revision <= view.revision) return Promise.resolve();
  if (event.kind === "waypoints_set") store.view({ waypoints: event.payload.waypoints as Waypoint[] });
  const plan = event.kind === "plan_updated" ? api.plan(view.plan.id).then((plan) => store.view({ plan })) : null;
  return Promise.all([plan, refresh(api, store, changedBy(event.kind))]).then(() => {});
}
