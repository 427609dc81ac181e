// What a plan's page and a past revision's page share: the state shown (the plan, its hazards, its
// waypoints and its simulation, all of one revision) with its terrain and TileMatrixSet put in the
// store, and the layout with the views every page of a plan has (overhead, 3D, playback, pose,
// plots, path check). The rover geometry follows the plan's rover.
import type { PlanState, RoverGeometry } from "../api/client";
import { mountPathCheck } from "../panels/pathCheck";
import { mountPlaybackBar } from "../panels/playbackBar";
import { mountPose } from "../panels/pose";
import type { AppContext, PlanContext } from "../state/context";
import { el, Panel } from "../ui/dom";
import { mountCloseup } from "../views/closeup";
import { mountOverhead } from "../views/overhead";
import { mountPlots } from "../views/plots";
import { mountScene3d } from "../views/scene3d";

/** Put ``state`` in the store as the open plan's view (``readOnly``: a past revision, not editable). */
export async function showState({ api, store }: AppContext, state: PlanState, readOnly = false): Promise<void> {
  const plan = state.plan;
  // The terrain and its TileMatrixSet, so the overhead view builds its tile layer when it mounts
  // (one request: the 3D view gets the same answer through api/). Without one it shows the image.
  const terrain = await api.terrain(plan.terrain_id);
  const tms = terrain.tiles ? await api.tileMatrixSet(terrain.tiles.tms).catch(() => null) : null;
  store.set({ view: { plan, terrain, tms, hazards: state.hazards, waypoints: state.waypoints,
    simulation: state.simulation, heights: null, revision: state.revision, waypointsVersion: plan.waypoints_version,
    mode: "pan", editing: null, rover: null, suggestions: [], proposal: null, problem: "", readOnly } });
  void api.heights(terrain.id, terrain.info.shape as [number, number]).then((heights) => store.view({ heights }));
}

export interface PlanPage {
  head: HTMLElement;
  side: HTMLElement;
  panels: Panel[];
  dispose(): void;
}

/** The page's layout with the views of every plan page mounted; the caller adds its own panels. */
export function mountPlanPage(root: HTMLElement, ctx: PlanContext, title: string): PlanPage {
  const head = el("div", { class: "head" }, el("h2", {}, title));
  const overheadStage = el("div", { class: "stage" });
  const sceneStage = el("div", { class: "stage" });
  const bottom = el("div", { class: "bottom" });
  const poseAndPlots = el("div", { class: "pose-plots" });
  const side = el("div", { class: "side" });
  const layout = el("div", { class: "plan" }, head, el("div", { class: "views" }, overheadStage, sceneStage), bottom, side);
  root.replaceChildren(layout);
  const panels: Panel[] = [mountOverhead(overheadStage, ctx), mountScene3d(sceneStage, ctx), mountCloseup(sceneStage, ctx),
    mountPlaybackBar(bottom, ctx), mountPathCheck(side, ctx)];
  bottom.append(poseAndPlots);
  panels.push(mountPose(poseAndPlots, ctx), mountPlots(poseAndPlots, ctx));
  const unsubscribeRover = followRover(ctx);
  return {
    head, side, panels,
    dispose: () => {
      unsubscribeRover();
      for (const p of panels) p.dispose();
      layout.remove();
      ctx.store.set({ view: null });
    },
  };
}

/** The plan names its rover by preset key or carries the geometry; the views want the geometry. */
function followRover({ api, store }: PlanContext): () => void {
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
  return unsubscribe;
}
