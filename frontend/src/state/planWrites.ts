// The one way a change reaches the server, and the one way everyone's changes reach the view.
//
// A write names the version of what it changes (api/ sends it as If-Match: "v<version>"), so a
// colleague's change to anything else never refuses it. When a colleague changed the very same object
// since, the user chooses (state/conflicts.ts): keep mine (the same write, based on their version) or
// keep theirs. The write's answer is shown at once; the simulation follows. Other people's changes
// arrive on the plan's event stream (api/live.ts) with what they changed; each part carries the
// revision of its last change, so nothing older ever replaces something newer (state/merge.ts).
import { ApiError, type Api, type Hazard, type Plan, type Waypoint } from "../api/client";
import type { PlanEvent } from "../api/live";
import { conflictOf, EditAgain, KeptTheirs } from "./conflicts";
import { withDriveEvent } from "./drives";
import type { AppContext, PlanContext } from "./context";
import { newerPlan, newerWaypoints, removeHazard, seen, upsertHazard } from "./merge";
import { withStatus } from "./planStatus";
import type { PlanView, Store } from "./store";

/** One change: what it writes and how its answer shows. */
export interface Write<T> {
  /** The command, as the conflict dialog names it. */
  label: string;
  /** The version of the object it changes as this user saw it (null: a creation, which needs none). */
  version: number | null;
  /** The user's edit, shown as "mine" if it runs into a colleague's. */
  mine: unknown;
  send: (planId: number, version: number | null) => Promise<T>;
  /** What the store shows once it is saved (e.g. the hazard the server answers). */
  shown: (answer: T, view: PlanView) => Partial<PlanView>;
}

/** Send one change; a true conflict asks the user, who keeps theirs (KeptTheirs is thrown) or mine. */
export async function write<T extends { revision: number }>(ctx: PlanContext, change: Write<T>): Promise<T> {
  const { store } = ctx;
  const planId = store.get().view?.plan.id;
  if (planId === undefined) throw new Error("no plan is open");
  let version = change.version;
  for (;;) {
    let answer: T;
    try {
      answer = await change.send(planId, version);
    } catch (e) {
      if (!(e instanceof ApiError) || e.code !== "edit_conflict") throw e;
      const choice = await ctx.conflicts.choose(conflictOf(e.detail, change.mine, change.label));
      const now = store.get().view;
      if (choice !== "mine") {
        if (now) store.view(theirsShown(e.detail.object ?? "", e.detail.current ?? null, now));
        throw choice === "edit" ? new EditAgain(change.mine, e.detail.current ?? null) : new KeptTheirs();
      }
      version = e.detail.current_version ?? version; // mine: the same write, on the version now
      continue;
    }
    const now = store.get().view;
    if (now) store.view({ ...change.shown(answer, now), ...seen(now, answer.revision) });
    await refreshSimulation(ctx.api, store, answer.revision);
    return answer;
  }
}

/** The colleague's version of ``what``, as the refused write's answer carries it. */
function theirsShown(what: string, current: unknown, view: PlanView): Partial<PlanView> {
  if (!current) return {};
  if (what === "hazard") return { hazards: upsertHazard(view.hazards, current as Hazard) };
  if (what === "waypoints") {
    const c = current as { waypoints: Waypoint[]; version: number };
    return newerWaypoints(view, c.waypoints, c.version);
  }
  return newerPlan(view, current as Plan);
}

// The simulation fetch in flight per store and the revision it was asked for: one's own write and its
// event on the stream both want the new revision's simulation, and one request serves both.
const inFlight = new WeakMap<Store, { planId: number; revision: number; done: Promise<void> }>();

/**
 * Fetch the plan's simulation; a slow answer about an older revision never replaces a newer one. With
 * ``revision``, nothing is fetched when that revision's simulation (or a newer one) is shown or already
 * on its way.
 */
export function refreshSimulation(api: Api, store: Store, revision?: number): Promise<void> {
  const view = store.get().view;
  if (!view) return Promise.resolve();
  if (revision !== undefined) {
    if ((view.simulation?.revision ?? -1) >= revision) return Promise.resolve();
    const pending = inFlight.get(store);
    if (pending && pending.planId === view.plan.id && pending.revision >= revision) return pending.done;
  }
  const asked = { planId: view.plan.id, revision: Math.max(revision ?? 0, view.revision), done: Promise.resolve() };
  asked.done = fetchSimulation(api, store, view.plan.id).finally(() => {
    if (inFlight.get(store) === asked) inFlight.delete(store);
  });
  inFlight.set(store, asked);
  return asked.done;
}

async function fetchSimulation(api: Api, store: Store, planId: number): Promise<void> {
  const simulation = await api.simulation(planId);
  const now = store.get().view;
  // The plan's simulation always names its revision (only a draft's, POST /api/simulate, has none).
  const revision = simulation.revision ?? 0;
  if (!now || now.plan.id !== planId || revision < (now.simulation?.revision ?? 0)) return;
  store.view({ simulation, ...seen(now, revision) });
}

/** After a refused edit (not a conflict: e.g. a hazard a colleague deleted): load the whole plan as it is now. */
export async function reload(api: Api, store: Store): Promise<void> {
  const view = store.get().view;
  if (!view) return;
  const state = await api.planState(view.plan.id);
  const now = store.get().view;
  if (!now || state.revision < now.revision) return;
  store.view({ plan: state.plan, hazards: state.hazards, waypoints: state.waypoints, simulation: state.simulation,
    revision: state.revision, waypointsVersion: state.plan.waypoints_version });
}

/** A change from the plan's event stream (anyone's, this user's too): shown from what the event carries. */
export function applyEvent({ api, store }: AppContext, event: PlanEvent): Promise<void> {
  const view = store.get().view;
  if (!view) return Promise.resolve();
  const payload = event.payload as Record<string, unknown>;
  const patch: Partial<PlanView> = seen(view, event.revision);
  let fetched: Promise<void> | null = null;
  if (event.kind === "hazard_added" || event.kind === "hazard_updated") {
    patch.hazards = upsertHazard(view.hazards, payload.hazard as Hazard);
  } else if (event.kind === "hazard_deleted") {
    patch.hazards = removeHazard(view.hazards, payload.hazard_id as number);
  } else if (event.kind === "waypoints_set") {
    Object.assign(patch, newerWaypoints(view, payload.waypoints as Waypoint[], event.revision));
  } else if (event.kind === "plan_status") { // approved, sent, back to draft…: no new revision, nothing else changed
    patch.plan = withStatus(view.plan, payload.status as Parameters<typeof withStatus>[1]);
    store.view(patch);
    return Promise.resolve();
  } else if (event.kind === "drive_added" || event.kind === "drive_deleted") { // no revision: only the drives list
    if (view.drives) store.view({ drives: { ...view.drives, list: withDriveEvent(view.drives.list, event.kind, payload) } });
    return Promise.resolve();
  } else if (event.kind === "plan_updated") {
    fetched = api.plan(view.plan.id).then((plan) => { const now = store.get().view; if (now) store.view(newerPlan(now, plan)); });
  } else { // an import names its hazards by id only; a kind from a newer server may have changed anything
    fetched = api.hazards(view.plan.id).then((hazards) => store.view({ hazards }));
  }
  store.view(patch);
  return Promise.all([fetched, refreshSimulation(api, store, event.revision)]).then(() => {});
}
