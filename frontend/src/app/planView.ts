// A plan's page: the toolbar, the overhead and 3D views, playback with the pose and the plots, and
// the side panels. This is where the plan context is made and handed to every mount; the views and
// panels never see each other, only the store, the history and the one playback clock.
import { ApiError, type Hazard, type HazardIn, type JobOut } from "../api/client";
import { subscribePlan } from "../api/live";
import { mountConflictDialog } from "../panels/conflictDialog";
import { mountDrives } from "../panels/drives";
import { mountHazardDialog } from "../panels/hazardDialog";
import { mountHistory } from "../panels/history";
import { mountInterchange } from "../panels/interchange";
import { mountPeople } from "../panels/people";
import { mountRepair } from "../panels/repair";
import { mountSettings } from "../panels/settings";
import { mountStatus } from "../panels/status";
import { mountSuggestions } from "../panels/suggestions";
import { mountToolbar } from "../panels/toolbar";
import { mountWaypoints } from "../panels/waypoints";
import { Conflicts, EditAgain, KeptTheirs } from "../state/conflicts";
import type { AppContext, PlanContext } from "../state/context";
import { History } from "../state/history";
import { Playback } from "../state/playback";
import { applyEvent, reload } from "../state/planWrites";
import { PlanJobs } from "../state/jobs";
import { Presence } from "../state/presence";
import { WrittenVersions } from "../state/written";
import type { Panel } from "../ui/dom";
import { mountPlanPage, showState } from "./planPage";

/** Why an edit was refused, in the words the Path check shows. */
function notSaved(error: unknown): string {
  if (error instanceof ApiError && error.code === "not_found") {
    return `Not saved: ${error.message} (someone else deleted it). The current plan is shown.`;
  }
  return error instanceof ApiError && error.status === 409
    ? "Not saved: someone changed the plan first. The current plan is shown; make the change again."
    : error instanceof ApiError ? `Not saved: ${error.message}` : "Not saved: the server cannot be reached";
}

export async function mountPlanView(root: HTMLElement, app: AppContext, planId: number): Promise<Panel> {
  const { api, store } = app;
  performance.clearMarks("wits:plan-open-start");
  performance.mark("wits:plan-open-start");
  // One request for the plan, its hazards, its waypoints and its simulation, all of one revision.
  const state = await api.planState(planId);
  await showState(app, state);
  const history = new History(() => { if (store.get().view?.problem) store.view({ problem: "" }); }, (error) => {
    if (error instanceof EditAgain && error.theirs) { // the Hazard window, with the user's edit on theirs
      const theirs = error.theirs as Hazard;
      const draft = error.mine as HazardIn;
      store.view({ editing: { hazard: theirs, x: draft.x, y: draft.y, draft } });
      return;
    }
    if (error instanceof KeptTheirs) return; // the user chose the colleague's version: nothing went wrong
    store.view({ problem: notSaved(error) });
    void reload(api, store);
  });
  const ctx: PlanContext = { api, store, history, playback: new Playback(), conflicts: new Conflicts(),
    written: new WrittenVersions(), presence: new Presence(), jobs: new PlanJobs(api) };
  const page = mountPlanPage(root, ctx, store.get().view!.plan.name);
  const panels: Panel[] = [
    mountToolbar(page.head, ctx),
    mountHazardDialog(root, ctx),
    mountConflictDialog(root, ctx),
    mountStatus(page.side, ctx),
    mountDrives(page.side, ctx),
    mountPeople(page.side, ctx),
    mountWaypoints(page.side, ctx),
    mountSettings(page.side, ctx),
    mountSuggestions(page.side, ctx),
    mountRepair(page.side, ctx),
    mountInterchange(page.side, ctx),
    mountHistory(page.side, ctx),
  ];

  // From the event that made the state shown: a change committed since, before the socket opened, still comes.
  const stream = subscribePlan(planId, state.event_id || null, (event) => void applyEvent(ctx, event),
    (message) => {
      if (message.type === "job") ctx.jobs.apply(message.job as JobOut); // a job of this plan moved
      // simulation_ready: nothing to do, the app asked for it on the change (that read waits for it)
      else if (message.type !== "simulation_ready") ctx.presence.apply(message);
    }, () => ctx.presence.attach(stream.send),
    // The session ended meanwhile (logged out elsewhere, password changed, account disabled): the login page.
    (code) => { if (code === 4401) store.set({ session: null }); });
  // What this user has open is theirs to show: the hazard in the Hazard window.
  const unsubscribeEditing = store.subscribe((state) => {
    const hazard = state.view?.editing?.hazard;
    ctx.presence.report({ selected: hazard ? { kind: "hazard", id: hazard.id } : null });
  });
  return {
    dispose: () => {
      stream.close();
      unsubscribeEditing();
      ctx.presence.dispose();
      ctx.playback.dispose();
      ctx.conflicts.dispose();
      ctx.jobs.dispose();
      for (const p of panels) p.dispose();
      page.dispose();
    },
  };
}
