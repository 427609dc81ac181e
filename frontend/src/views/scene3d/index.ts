// The 3D view: the terrain (ground.ts: chunked level of detail from the terrain's height and image
// tiles, or before they exist two meshes from the pyramid with the overhead image), the coloured
// path and the hazards (overlays.ts), and the articulated rover posed at the playback position
// (roverRig.ts), with an orbit camera or a follow camera that keeps the rover in the middle. It
// renders only when something moved (a software renderer pays for every frame); what must be
// rebuilt and when is decided in changes.ts. This is the wiring.
import type { PlanContext } from "../../state/context";
import { poseAt } from "../../state/samples";
import { el, Panel } from "../../ui/dom";
import { DrapeThrottle, FrameRequests, heightsArrived, isReady } from "./changes";
import { SceneGround, worldFrame } from "./ground";
import { disposeTree, Drapes } from "./overlays";
import { RoverRig } from "./roverRig";
import { createStage, fitStage, frameTerrain, pickHazards } from "./stage";

export function mountScene3d(root: HTMLElement, { api, store, playback }: PlanContext): Panel {
  const follow = el("button", { type: "button", "aria-pressed": "true", class: "secondary" }, "Follow camera");
  const shade = el("button", { type: "button", "aria-pressed": "true", class: "secondary", hidden: "" }, "Shade relief");
  const buttons = el("div", { class: "scene3d-buttons" }, shade, follow);
  const wrap = el("div", { class: "scene3d", "data-testid": "scene-3d", "data-ready": "false", "data-frames": "0" }, buttons);
  root.append(wrap);
  let view = store.get().view!;
  const { origin, size } = worldFrame(view.terrain);
  const stage = createStage(wrap, size);
  if (!stage) {
    wrap.append(el("p", { class: "problem" }, "This browser cannot show the 3D view (no WebGL)."));
    return { dispose: () => wrap.remove() };
  }
  const { renderer, scene, camera, controls } = stage;
  const frames = new FrameRequests(drawFrame);
  const requestRender = () => frames.request();
  const ground = new SceneGround(api, view.terrain, origin, scene, () => view.heights, {
    changed: () => requestRender(),
    coarseLoaded: () => { followCamera(); sync(true); },
    failed: () => wrap.append(el("p", { class: "problem" }, "The terrain heights cannot be loaded.")),
  });
  // Wide enough to read at the framed zoom (about 2 px a metre on a 100 m terrain in a 500 px view).
  const drapes = new Drapes(scene, origin, Math.max(0.5, size / 120));
  const rover = new RoverRig(stage, origin);
  const drape = new DrapeThrottle();
  let drawn = 0, drapeTimer = 0;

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

  function drawFrame(): void {
    followCamera();
    renderer.render(scene, camera);
    wrap.dataset.frames = String(++drawn);
    wrap.dataset.relief = ground.lit ? "vertex" : "image"; // who shades the relief (relief.ts)
    if (ground.chunked) {
      wrap.dataset.triangles = String(renderer.info.render.triangles); // drawn in this frame
      wrap.dataset.complete = String(ground.chunked.complete); // every chunk wanted is drawn
    }
    if (wrap.dataset.ready !== "true" && isReady({ heights: ground.coarse !== null, terrainDrawn: ground.drawn,
      hasPath: Boolean(view.simulation?.samples), roverShown: rover.shown })) {
      wrap.dataset.ready = "true";
      performance.mark("wits:scene-first-frame");
    }
  }

  shade.hidden = !ground.shadable; // a hillshade carries its own shading
  shade.addEventListener("click", () => {
    const on = shade.getAttribute("aria-pressed") !== "true";
    shade.setAttribute("aria-pressed", String(on));
    ground.setShading(on);
    requestRender();
  });
  follow.addEventListener("click", () => {
    follow.setAttribute("aria-pressed", String(rover.toggleFollow()));
    requestRender();
  });
  controls.addEventListener("change", requestRender);
  pickHazards(stage, () => drapes.hazards, (id) => view.hazards.find((h) => h.id === id),
    (hazard) => store.view({ editing: { hazard, x: hazard.x, y: hazard.y } }));
  // The terrain framed at first and on each resize until the user moves the camera.
  let moved = false;
  controls.addEventListener("start", () => { moved = true; });
  const relief = (() => { const zr = (view.terrain.info as { z_range?: [number, number] }).z_range;
    return zr ? zr[1] - zr[0] : 0; })();
  const observer = new ResizeObserver(() => {
    fitStage(stage, wrap);
    if (!moved && !rover.engaged) frameTerrain(stage, size, relief);
    requestRender();
  });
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
  const unsubscribeClock = playback.subscribe((p) => {
    if (p.playing && rover.following && !rover.engaged) rover.engage(); // the drive is played: join the rover
    placeRover();
  });
  loadRover();
  fitStage(stage, wrap);
  frameTerrain(stage, size, relief);
  requestRender();
  return {
    dispose: () => {
      frames.stop();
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
