// The 3D view: the terrain (ground.ts: chunked level of detail from the terrain's height and image
// tiles, or before they exist two meshes from the pyramid with the overhead image), the coloured
// path and the hazards (overlays.ts), and the articulated rover posed at the playback position
// (roverRig.ts), with an orbit camera or a follow camera that keeps the rover in the middle. It
// renders only when something moved (a software renderer pays for every frame); what must be
// rebuilt and when is decided in changes.ts. This is the wiring.
import * as THREE from "three";
import type { PlanContext } from "../../state/context";
import { poseAt } from "../../state/samples";
import { el, Panel } from "../../ui/dom";
import { DrapeThrottle, heightsArrived, isReady } from "./changes";
import { SceneGround } from "./ground";
import { disposeTree, Drapes } from "./overlays";
import { pickHazards } from "./picking";
import { RoverRig } from "./roverRig";
import { createStage, fitStage } from "./stage";
import type { Bounds } from "./terrain";

export function mountScene3d(root: HTMLElement, { api, store, playback }: PlanContext): Panel {
  const follow = el("button", { type: "button", "aria-pressed": "false", class: "secondary" }, "Follow camera");
  const wrap = el("div", { class: "scene3d", "data-testid": "scene-3d", "data-ready": "false", "data-frames": "0" }, follow);
  root.append(wrap);
  let view = store.get().view!;
  const [x0, y0, x1, y1] = view.terrain.info.bounds as Bounds;
  const zr = (view.terrain.info as { z_range?: [number, number] }).z_range;
  // Shift the world so GPU float32 keeps centimetres on projected coordinates of 10⁶ m.
  const origin = new THREE.Vector3((x0 + x1) / 2, (y0 + y1) / 2, zr ? zr[0] : 0);
  const size = Math.max(x1 - x0, y1 - y0);
  const stage = createStage(wrap, size);
  if (!stage) {
    wrap.append(el("p", { class: "problem" }, "This browser cannot show the 3D view (no WebGL)."));
    return { dispose: () => wrap.remove() };
  }
  const { renderer, scene, camera, controls } = stage;
  const ground = new SceneGround(api, view.terrain, origin, scene, () => view.heights, {
    changed: () => requestRender(),
    coarseLoaded: () => { followCamera(); sync(true); },
    failed: () => wrap.append(el("p", { class: "problem" }, "The terrain heights cannot be loaded.")),
  });
  const drapes = new Drapes(scene, origin, Math.max(0.25, size / 600));
  const rover = new RoverRig(stage, origin);
  const drape = new DrapeThrottle();
  let frames = 0, queued = false, alive = true, drapeTimer = 0;

  /** Let the terrain's detail follow the camera and the rover; re-drape on finer heights. */
  function followCamera(): void {
    const stats = ground.follow(camera, controls.target, renderer.domElement.height, rover.focus, rover.at);
    if (stats) Object.assign(wrap.dataset, stats);
    if (!ground.chunked || !ground.coarse) return;
    const when = drape.decide(ground.chunked.finestHeights, performance.now());
    if (when === "now") sync(true);
    else if (when !== null) drapeTimer = window.setTimeout(() => { drape.woke(); requestRender(); }, when);
  }

  function placeRover(): void {
    if (!rover.model) return;
    const columns = view.simulation?.samples;
    rover.place(columns ? poseAt(columns, playback.get().s) : null);
    requestRender();
  }

  /** Rebuild the overlays that changed (all of them on a new ground) once the ground is known. */
  function sync(redrape = false): void {
    if (ground.coarse && drapes.sync(view, (x, y) => ground.heightAt(x, y), redrape)) placeRover();
  }

  function requestRender(): void {
    if (queued || !alive) return;
    queued = true;
    requestAnimationFrame(() => {
      queued = false;
      if (!alive) return;
      followCamera();
      renderer.render(scene, camera);
      wrap.dataset.frames = String(++frames);
      if (ground.chunked) {
        wrap.dataset.triangles = String(renderer.info.render.triangles); // drawn in this frame
        wrap.dataset.complete = String(ground.chunked.complete); // every chunk wanted is drawn
      }
      if (wrap.dataset.ready !== "true" && isReady({ heights: ground.coarse !== null, terrainDrawn: ground.drawn,
        hasPath: Boolean(view.simulation?.samples), roverShown: rover.shown })) {
        wrap.dataset.ready = "true";
        performance.mark("wits:scene-first-frame");
      }
    });
  }

  follow.addEventListener("click", () => {
    follow.setAttribute("aria-pressed", String(rover.toggleFollow()));
    requestRender();
  });
  controls.addEventListener("change", requestRender);
  pickHazards(stage, () => drapes.hazards, (id) => view.hazards.find((h) => h.id === id),
    (hazard) => store.view({ editing: { hazard, x: hazard.x, y: hazard.y } }));
  const observer = new ResizeObserver(() => { fitStage(stage, wrap); requestRender(); });
  observer.observe(wrap);
  const loadRover = () => { if (rover.load(view.rover)) placeRover(); };
  const unsubscribeStore = store.subscribe((state) => {
    if (!state.view) return;
    const arrived = heightsArrived(view.heights, state.view.heights);
    view = state.view;
    loadRover();
    if (arrived) { ground.setFine(view.heights!); followCamera(); }
    sync(arrived); // re-drape the path and hazards on the finer surface
  });
  const unsubscribeClock = playback.subscribe(placeRover);
  loadRover();
  fitStage(stage, wrap);
  requestRender();
  return {
    dispose: () => {
      alive = false;
      clearTimeout(drapeTimer);
      unsubscribeStore();
      unsubscribeClock();
      observer.disconnect();
      controls.dispose();
      disposeTree(scene);
      ground.dispose();
      rover.dispose();
      renderer.dispose();
      wrap.remove();
    },
  };
}
