// A plan: toolbar, the overhead and 3D views, playback with the pose and the plots, and the side
// panels (path check, waypoints, settings). One playback clock drives every view of the position.
import { Api, ApiError, RoverGeometry } from "../api/client";
import { subscribePlan } from "../api/live";
import { History, refresh, reload } from "../state/commands";
import { Playback } from "../state/playback";
import type { Mode, Store } from "../state/store";
import { mountOverhead } from "../views/overhead";
import { mountPlots } from "../views/plots";
import { mountScene3d } from "../views/scene3d";
import { mountHazardDialog } from "./hazardDialog";
import { el, Panel } from "./panel";
import { mountPathCheck } from "./pathCheck";
import { mountPlaybackBar } from "./playbackBar";
import { mountPose } from "./pose";
import { mountInterchange } from "./interchange";
import { mountRepair } from "./repair";
import { mountSettings } from "./settings";
import { mountSuggestions } from "./suggestions";
import { mountWaypoints } from "./waypoints";

export async function mountPlanView(root: HTMLElement, api: Api, store: Store, planId: number): Promise<Panel> {
  performance.clearMarks("wits:plan-open-start");
  performance.mark("wits:plan-open-start");
  const plan = await api.plan(planId);
  // The terrain's TileMatrixSet comes as soon as the terrain is known, beside the hazards and
  // waypoints, so the overhead view builds its tile layer when it mounts (one request: the 3D view
  // gets the same answer through api/). Without it the overhead view shows the single image.
  const terrainAndTms = api.terrain(plan.terrain_id).then(async (terrain) =>
    [terrain, terrain.tiles ? await api.tileMatrixSet(terrain.tiles.tms).catch(() => null) : null] as const);
  const [[terrain, tms], hazards, waypoints] = await Promise.all([terrainAndTms, api.hazards(planId),
    api.waypoints(planId)]);
  store.set({ view: { plan, terrain, tms, hazards, waypoints: waypoints.waypoints, simulation: null, heights: null,
    revision: plan.revision, mode: "pan", editing: null, rover: null, suggestions: [], proposal: null } });
  void refresh(api, store);
  void api.heights(terrain.id, terrain.info.shape as [number, number]).then((heights) => store.view({ heights }));
  const playback = new Playback();

  const undoButton = el("button", { type: "button" }, "Undo");
  const redoButton = el("button", { type: "button" }, "Redo");
  const problem = el("p", { role: "alert", class: "problem" });
  const history = new History(() => {
    undoButton.disabled = !history.canUndo;
    redoButton.disabled = !history.canRedo;
    problem.textContent = "";
  }, (error) => {
    problem.textContent = error instanceof ApiError && error.status === 409
      ? "Not saved: someone changed the plan first. The current plan is shown; make the change again."
      : error instanceof ApiError ? `Not saved: ${error.message}` : "Not saved: the server cannot be reached";
    void reload(api, store);
  });
  undoButton.disabled = redoButton.disabled = true;
  undoButton.addEventListener("click", () => void history.undo());
  // Ctrl+Z / Ctrl+Shift+Z (⌘ on a Mac), except while typing, where the field's own undo applies.
  const onKey = (e: KeyboardEvent) => {
    const typing = e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement;
    if (!(e.ctrlKey || e.metaKey) || typing || store.get().view?.editing) return;
    const key = e.key.toLowerCase();
    if (key === "z" && !e.shiftKey) { e.preventDefault(); void history.undo(); }
    else if ((key === "z" && e.shiftKey) || key === "y") { e.preventDefault(); void history.redo(); }
  };
  document.addEventListener("keydown", onKey);
  redoButton.addEventListener("click", () => void history.redo());
  const modeButton = (label: string, mode: Mode) => {
    const b = el("button", { type: "button", "aria-pressed": "false" }, label);
    b.addEventListener("click", () => store.view({ mode: store.get().view!.mode === mode ? "pan" : mode }));
    return b;
  };
  const hazardMode = modeButton("Add hazard", "hazard");
  const waypointMode = modeButton("Add waypoints", "waypoint");
  const back = el("a", { href: "#/" }, "All plans");
  const title = el("h2", {}, plan.name);
  const toolbar = el("div", { class: "toolbar", role: "toolbar", "aria-label": "Plan tools" }, back, hazardMode,
    waypointMode, undoButton, redoButton);
  const overheadStage = el("div", { class: "stage" });
  const sceneStage = el("div", { class: "stage" });
  const bottom = el("div", { class: "bottom" });
  const poseAndPlots = el("div", { class: "pose-plots" });
  const side = el("div", { class: "side" });
  const layout = el("div", { class: "plan" }, el("div", { class: "head" }, title, toolbar),
    el("div", { class: "views" }, overheadStage, sceneStage), bottom, side);
  root.replaceChildren(layout);
  const panels: Panel[] = [
    mountOverhead(overheadStage, api, store, history, playback),
    mountScene3d(sceneStage, api, store, playback),
    mountPlaybackBar(bottom, store, playback),
    mountHazardDialog(root, api, store, history),
    mountPathCheck(side, store, playback, problem),
    mountWaypoints(side, api, store, history),
    mountSettings(side, api, store, history),
    mountSuggestions(side, api, store, history),
    mountRepair(side, api, store, history),
    mountInterchange(side, api, store, history),
  ];
  bottom.append(poseAndPlots);
  panels.push(mountPose(poseAndPlots, store, playback), mountPlots(poseAndPlots, store, playback));

  // Other people's changes: fetch what changed, unless it is the revision we already have.
  const unsubscribeLive = subscribePlan(planId, (event) => {
    const view = store.get().view;
    if (!view || event.revision <= view.revision) return;
    if (event.kind === "waypoints_set") store.view({ waypoints: event.payload.waypoints as { x: number; y: number }[] });
    if (event.kind === "plan_updated") void api.plan(planId).then((plan) => store.view({ plan }));
    void refresh(api, store);
  });
  let roverKey = "";
  const unsubscribe = store.subscribe((state) => {
    const view = state.view;
    if (!view) return;
    hazardMode.setAttribute("aria-pressed", String(view.mode === "hazard"));
    waypointMode.setAttribute("aria-pressed", String(view.mode === "waypoint"));
    const key = JSON.stringify(view.plan.rover);
    if (key !== roverKey) {
      roverKey = key;
      const rover = view.plan.rover;
      void (typeof rover === "string" ? api.rover(rover) : Promise.resolve(rover as RoverGeometry)).then((g) => {
        if (roverKey === key) store.view({ rover: g });
      });
    }
  });
  store.view({}); // run the subscription once for the plan as loaded
  return {
    dispose: () => {
      unsubscribeLive();
      unsubscribe();
      document.removeEventListener("keydown", onKey);
      playback.dispose();
      for (const p of panels) p.dispose();
      layout.remove();
      store.set({ view: null });
    },
  };
}
