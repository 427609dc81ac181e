// A plan's page: the toolbar, the overhead and 3D views, playback with the pose and the plots, and
// the side panels. This is where the plan context is made and handed to every mount; the views and
// panels never see each other, only the store, the history and the one playback clock.
import { ApiError, RoverGeometry } from "../api/client";
import { subscribePlan } from "../api/live";
import { mountConflictDialog } from "../panels/conflictDialog";
import { mountHazardDialog } from "../panels/hazardDialog";
import { mountInterchange } from "../panels/interchange";
import { mountPathCheck } from "../panels/pathCheck";
import { mountPeople } from "../panels/people";
import { mountPlaybackBar } from "../panels/playbackBar";
import { mountPose } from "../panels/pose";
import { mountRepair } from "../panels/repair";
import { mountSettings } from "../panels/settings";
import { mountSuggestions } from "../panels/suggestions";
import { mountToolbar } from "../panels/toolbar";
import { mountWaypoints } from "../panels/waypoints";
import type { AppContext, PlanContext } from "../state/context";
import { Conflicts, KeptTheirs } from "../state/conflicts";
import { History } from "../state/history";
import { Playback } from "../state/playback";
import { Presence, type PresenceMessage } from "../state/presence";
import { applyEvent, reload } from "../state/planWrites";
import { WrittenVersions } from "../state/written";
import { el, Panel } from "../ui/dom";
import { mountOverhead } from "../views/overhead";
import { mountPlots } from "../views/plots";
import { mountScene3d } from "../views/scene3d";

/** Why an edit was refused, in the words the Path check shows. */
function notSaved(error: unknown): string {
  if (error instanceof ApiError && error.code === "not_found") {
    return `Not saved: ${error.message} (someone else deleted it). The current plan is shown.`;
  }
  return error instanceof ApiError && error.status === 409
    ? "Not saved: someone changed the plan first. The current plan is shown; make the change again."
    : error instanceof ApiError ? `Not saved: ${error.message}` : "Not saved: the server cannot be reached";
}

export async function mountPlanView(root: HTMLElement, { api, store }: AppContext, planId: number): Promise<Panel> {
  performance.clearMarks("wits:plan-open-start");
  performance.mark("wits:plan-open-start");
  // One request for the plan, its hazards, its waypoints and its simulation, all of one revision;
  // then the terrain and its TileMatrixSet, so the overhead view builds its tile layer when it mounts
  // (one request: the 3D view gets the same answer through api/). Without one it shows the image.
  const state = await api.planState(planId);
  const plan = state.plan;
  const terrain = await api.terrain(plan.terrain_id);
  const tms = terrain.tiles ? await api.tileMatrixSet(terrain.tiles.tms).catch(() => null) : null;
  store.set({ view: { plan, terrain, tms, hazards: state.hazards, waypoints: state.waypoints,
    simulation: state.simulation, heights: null, revision: state.revision, waypointsVersion: plan.waypoints_version,
    mode: "pan", editing: null, rover: null, suggestions: [], proposal: null, problem: "" } });
  void api.heights(terrain.id, terrain.info.shape as [number, number]).then((heights) => store.view({ heights }));

  const history = new History(() => { if (store.get().view?.problem) store.view({ problem: "" }); }, (error) => {
    if (error instanceof KeptTheirs) return; // the user chose the colleague's version: nothing went wrong
    store.view({ problem: notSaved(error) });
    void reload(api, store);
  });
  const ctx: PlanContext = { api, store, history, playback: new Playback(), conflicts: new Conflicts(),
    written: new WrittenVersions(), presence: new Presence() };

  const head = el("div", { class: "head" }, el("h2", {}, plan.name));
  const overheadStage = el("div", { class: "stage" });
  const sceneStage = el("div", { class: "stage" });
  const bottom = el("div", { class: "bottom" });
  const poseAndPlots = el("div", { class: "pose-plots" });
  const side = el("div", { class: "side" });
  const layout = el("div", { class: "plan" }, head, el("div", { class: "views" }, overheadStage, sceneStage), bottom, side);
  root.replaceChildren(layout);
  const panels: Panel[] = [
    mountToolbar(head, ctx),
    mountOverhead(overheadStage, ctx),
    mountScene3d(sceneStage, ctx),
    mountPlaybackBar(bottom, ctx),
    mountHazardDialog(root, ctx),
    mountConflictDialog(root, ctx),
    mountPathCheck(side, ctx),
    mountPeople(side, ctx),
    mountWaypoints(side, ctx),
    mountSettings(side, ctx),
    mountSuggestions(side, ctx),
    mountRepair(side, ctx),
    mountInterchange(side, ctx),
  ];
  bottom.append(poseAndPlots);
  panels.push(mountPose(poseAndPlots, ctx), mountPlots(poseAndPlots, ctx));

  const stream = subscribePlan(planId, (event) => void applyEvent(ctx, event),
    (message) => ctx.presence.apply(message as unknown as PresenceMessage), () => ctx.presence.attach(stream.send));
  // What this user has open is theirs to show: the hazard in the Hazard window.
  const unsubscribeEditing = store.subscribe((state) => {
    const hazard = state.view?.editing?.hazard;
    ctx.presence.report({ selected: hazard ? { kind: "hazard", id: hazard.id } : null });
  });
  // The plan names its rover by preset key or carries the geometry; the views want the geometry.
  let roverKey = "";
  const loadRover = () => {
    const view = store.get().view;
    const key = JSON.stringify(view?.plan.rover);
    if (!view || key === roverKey) return;
    roverKey = key;
    const rover = view.plan.rover;
    void (typeof rover === "string" ? api.rover(rover) : Promise.resolve(rover as RoverGeometry)).then((g) => {
      if (roverKey === key) store.view({ rover: g });
    });
  };
  const unsubscribe = store.subscribe(loadRover);
  loadRover();
  return {
    dispose: () => {
      stream.close();
      unsubscribeEditing();
      ctx.presence.dispose();
      unsubscribe();
      ctx.playback.dispose();
      ctx.conflicts.dispose();
      for (const p of panels) p.dispose();
      layout.remove();
      store.set({ view: null });
    },
  };
}
