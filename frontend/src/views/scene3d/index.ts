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
import { mountGhost } from "./ghost";
import { SceneGround, worldFrame } from "./ground";
import { disposeTree, Drapes } from "./overlays";
import { RoverRig } from "./roverRig";
import { ribbonWidth, routeBox } from "./framing";
import { roverOnScreen } from "./roverRig";
import { createStage, fitStage, frameTerrain, pickHazards } from "./stage";

export function mountScene3d(root: HTMLElement, ctx: PlanContext): Panel {
  const { api, store, playback } = ctx;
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
    coarseLoaded: () => { frame(); followCamera(); sync(true); },
    failed: () => wrap.append(el("p", { class: "problem" }, "The terrain heights cannot be loaded.")),
  });
  // The ribbon is the rover's swath; the framing puts the route at a scale where it reads.
  const drapes = new Drapes(scene, origin, ribbonWidth(view.rover));
  const rover = new RoverRig(stage, origin);
  const disposeGhost = mountGhost(stage, origin, ctx, wrap, requestRender); // the executed pose of the drive selected
  const drape = new DrapeThrottle();
  let drawn = 0, drapeTimer = 0;

  /** Let the terrain's detail follow the camera and the rover; re-drape on finer heights. */
  function followCamera(): void {
    const stats = ground.follow(camera, controls.target, renderer.domElement.height, rover.focus, rover.at);
    if (stats) Object.assign(wrap.dataset, stats);
    if (!ground.chunked || !ground.coarse) return;
    const when = drape.decide(ground.chunked.drapeVersion, performance.now());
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
    rover.mark(renderer.domElement.clientHeight);
    renderer.render(scene, camera);
    wrap.dataset.roverMarked = String(rover.marked);
    wrap.dataset.frames = String(++drawn);
    tellRoverOnScreen();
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

  /** Where the rover is drawn, for what lies over the view (the close-up moves out of its way). */
  let roverPx = "";
  function tellRoverOnScreen(): void {
    const at = rover.model && rover.shown ? roverOnScreen(rover.model.root.position, camera, renderer.domElement) : null;
    const key = at ? `${Math.round(at.x)},${Math.round(at.y)}` : "";
    if (key === roverPx) return;
    roverPx = key;
    wrap.dataset.roverPx = key; // CSS pixels in the canvas
    wrap.dispatchEvent(new CustomEvent("wits:rover-on-screen", { bubbles: true, detail: at }));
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
  // With a route, at the route (framing.ts): framed again when the route's box changes, until then.
  let framedBox = "";
  const frame = (force = false) => {
    const box = routeBox(view.waypoints, origin, (x, y) => (ground.coarse ? ground.heightAt(x, y, false) : null));
    const key = JSON.stringify(box);
    if (moved || rover.engaged || (!force && key === framedBox)) return;
    framedBox = key;
    frameTerrain(stage, size, relief, box);
    requestRender();
  };
  const observer = new ResizeObserver(() => {
    fitStage(stage, wrap);
    frame(true);
    requestRender();
  });
  observer.observe(wrap);
  const loadRover = () => { if (rover.load(view.rover)) placeRover(); };
  const unsubscribeStore = store.subscribe((state) => {
    if (!state.view) return;
    const arrived = heightsArrived(view.heights, state.view.heights);
    view = state.view;
    drapes.width = ribbonWidth(view.rover);
    frame();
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
  frame(true);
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
      disposeGhost();
      renderer.dispose();
      wrap.remove();
    },
  };
}
