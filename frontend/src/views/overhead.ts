// The overhead view: the terrain image from above with hazards, the coloured path and waypoints.
// Pan and zoom by mouse, touchpad and keyboard; drag a waypoint to move it, click on a segment (in
// waypoint mode) to insert one, drag a hazard's rim to change its radius. While dragging, the path
// is recoloured from the stateless simulation; the drop is one undoable command.
import type { Api, Hazard, HazardIn } from "../api/client";
import type { Panel } from "../panels/panel";
import { el } from "../panels/panel";
import type { History } from "../state/commands";
import { editHazard, editWaypoints } from "../state/commands";
import { insertAfter, moveTo, nearestSegment, Point, pointNear } from "../state/geometry";
import { heightAt } from "../state/heights";
import type { Playback } from "../state/playback";
import { markRecoloured } from "../state/perf";
import { Previewer } from "../state/preview";
import { pointAt } from "../state/samples";
import type { Store } from "../state/store";
import { drawOverhead, Frame, toScreen, toWorld } from "./overheadDraw";

export { CLASS_COLOURS } from "./overheadDraw";

const GRAB_PX = 8; // how close (screen pixels) a press must be to grab a waypoint, a rim or a segment

type Gesture =
  | { kind: "pan"; x: number; y: number; moved: boolean }
  | { kind: "waypoint"; index: number; before: Point[]; moved: boolean }
  | { kind: "radius"; hazard: Hazard; moved: boolean };

const hazardIn = (h: Hazard): HazardIn => ({ x: h.x, y: h.y, z: h.z, radius: h.radius, comment: h.comment,
  source: h.source === "auto" ? "auto" : "manual" });

export function mountOverhead(root: HTMLElement, api: Api, store: Store, history: History, playback: Playback): Panel {
  const canvas = el("canvas", { tabindex: "0", "aria-label": "Overhead view of the terrain", role: "img" });
  const readout = el("div", { class: "readout", "data-testid": "cursor-readout" }, "move over the terrain");
  const wrap = el("div", { class: "overhead", "data-testid": "overhead-view", "data-ready": "false" }, canvas, readout);
  root.append(wrap);
  const ctx = canvas.getContext("2d")!;
  const image = new Image();
  const previewer = new Previewer(api, store);
  let frame: Frame | null = null;
  let userMoved = false; // until the user pans or zooms, the terrain stays fitted to the canvas
  let view = store.get().view!;
  let insertHint: Point | null = null;
  let gesture: Gesture | null = null;
  image.onload = () => draw();
  image.src = api.imageUrl(view.terrain.id);

  function fit(): void {
    const [x0, y0, x1, y1] = view.terrain.info.bounds as [number, number, number, number];
    const scale = Math.min(canvas.width / (x1 - x0), canvas.height / (y1 - y0));
    frame = { scale, ox: (x0 + x1) / 2 - canvas.width / 2 / scale, oy: (y0 + y1) / 2 + canvas.height / 2 / scale };
  }

  function resize(): void {
    const r = wrap.getBoundingClientRect();
    canvas.width = Math.max(200, Math.floor(r.width));
    canvas.height = Math.max(200, Math.floor(r.height - 28));
    // One canvas pixel per CSS pixel, so screen and world map exactly.
    canvas.style.width = `${canvas.width}px`;
    canvas.style.height = `${canvas.height}px`;
    if (!frame || !userMoved) fit();
    draw();
  }

  let drawnSimulation: unknown = null;
  function draw(): void {
    if (!frame) return;
    const s = view.simulation?.samples ? playback.get().s : null;
    drawOverhead(ctx, frame, view, { image, s, insertHint });
    if (view.simulation !== drawnSimulation) {
      drawnSimulation = view.simulation;
      markRecoloured();
    }
    if (wrap.dataset.ready !== "true" && image.complete && image.naturalWidth && (view.simulation || view.waypoints.length < 2)) {
      wrap.dataset.ready = "true";
      performance.measure("wits:plan-open", "wits:plan-open-start");
    }
  }

  const px = () => GRAB_PX / frame!.scale; // GRAB_PX in metres at the current zoom
  const hazardAt = (x: number, y: number) =>
    view.hazards.find((h) => Math.hypot(h.x - x, h.y - y) <= Math.max(h.radius, px() / 2));
  const rimAt = (x: number, y: number) =>
    view.hazards.find((h) => Math.abs(Math.hypot(h.x - x, h.y - y) - h.radius) <= px() / 2);

  function centreOn(s: number): void {
    const at = pointAt(view.simulation?.samples, s);
    if (!at || !frame) return;
    const [x, y] = toScreen(frame, ...at);
    if (x >= 0 && y >= 0 && x <= canvas.width && y <= canvas.height) return; // already in view
    frame.ox = at[0] - canvas.width / 2 / frame.scale;
    frame.oy = at[1] + canvas.height / 2 / frame.scale;
    userMoved = true;
  }

  let cursor: [number, number] | null = null;
  function showReadout(): void {
    if (!cursor) return;
    const [x, y] = cursor;
    const z = heightAt(view.heights, x, y);
    readout.textContent = `x ${x.toFixed(2)} m, y ${y.toFixed(2)} m, z ${z === null ? "—" : `${z.toFixed(2)} m`}`;
  }

  const local = (e: MouseEvent): [number, number] => {
    const r = canvas.getBoundingClientRect();
    return [e.clientX - r.left, e.clientY - r.top];
  };
  canvas.addEventListener("mousedown", (e) => {
    const [sx, sy] = local(e);
    const [x, y] = toWorld(frame!, sx, sy);
    const index = view.mode === "hazard" ? -1 : pointNear(view.waypoints, { x, y }, px());
    const rim = view.mode === "pan" ? rimAt(x, y) : undefined;
    if (index >= 0) gesture = { kind: "waypoint", index, before: view.waypoints, moved: false };
    else if (rim) gesture = { kind: "radius", hazard: rim, moved: false };
    else gesture = { kind: "pan", x: sx, y: sy, moved: false };
  });
  canvas.addEventListener("mousemove", (e) => {
    const [sx, sy] = local(e);
    const [x, y] = toWorld(frame!, sx, sy);
    cursor = [x, y];
    showReadout();
    const g = gesture;
    if (g?.kind === "pan" && (g.moved || Math.abs(sx - g.x) + Math.abs(sy - g.y) > 3)) {
      frame!.ox -= (sx - g.x) / frame!.scale;
      frame!.oy += (sy - g.y) / frame!.scale;
      userMoved = true;
      gesture = { ...g, x: sx, y: sy, moved: true };
    } else if (g?.kind === "waypoint") {
      g.moved = true;
      const waypoints = moveTo(store.get().view!.waypoints, g.index, { x, y });
      store.view({ waypoints });
      previewer.show({ waypoints, hazards: view.hazards.map(hazardIn) });
    } else if (g?.kind === "radius") {
      g.moved = true;
      const radius = Math.max(0.05, Math.hypot(x - g.hazard.x, y - g.hazard.y));
      const hazards = view.hazards.map((h) => (h.id === g.hazard.id ? { ...h, radius } : h));
      store.view({ hazards });
      previewer.show({ waypoints: view.waypoints, hazards: hazards.map(hazardIn) });
    }
    const hit = !g && view.mode === "waypoint" ? nearestSegment(view.waypoints, { x, y }) : null;
    insertHint = hit && hit.distance <= px() ? hit.point : null;
    const over = hazardAt(x, y);
    const suggested = over ? undefined : view.suggestions.find((s) => Math.hypot(s.x - x, s.y - y) <= s.radius);
    canvas.title = over ? over.comment || "hazard" : suggested ? `suggested: ${suggested.comment}` : "";
    canvas.style.cursor = g?.kind === "waypoint" || pointNear(view.waypoints, { x, y }, px()) >= 0 ? "move"
      : view.mode === "pan" && rimAt(x, y) ? "ew-resize" : "crosshair";
    draw();
  });
  canvas.addEventListener("mouseup", (e) => {
    const g = gesture;
    gesture = null;
    if (!g) return;
    const [x, y] = toWorld(frame!, ...local(e));
    if (g.kind === "waypoint" && g.moved) {
      previewer.stop();
      const final = moveTo(g.before, g.index, { x, y });
      void history.run(editWaypoints(api, store, () => final, g.before));
      return;
    }
    if (g.kind === "radius" && g.moved) {
      previewer.stop();
      const radius = Math.max(0.05, Math.hypot(x - g.hazard.x, y - g.hazard.y));
      void history.run(editHazard(api, store, g.hazard.id, { ...hazardIn(g.hazard), radius }, hazardIn(g.hazard)));
      return;
    }
    if (g.kind === "pan" && g.moved) return;
    click(x, y, g.kind === "waypoint");
  });
  canvas.addEventListener("mouseleave", () => { insertHint = null; draw(); });

  function click(x: number, y: number, onWaypoint: boolean): void {
    const mode = view.mode;
    if (mode === "hazard") store.view({ editing: { hazard: null, x, y } });
    else if (mode === "waypoint" && !onWaypoint) {
      const hit = nearestSegment(view.waypoints, { x, y });
      const change = hit && hit.distance <= px()
        ? (list: Point[]) => insertAfter(list, hit.index, hit.point)
        : (list: Point[]) => [...list, { x, y }];
      insertHint = null;
      void history.run(editWaypoints(api, store, change));
    } else if (mode === "pan") {
      const hazard = hazardAt(x, y);
      const suggestion = view.suggestions.find((s) => Math.hypot(s.x - x, s.y - y) <= Math.max(s.radius, px() / 2));
      if (hazard) store.view({ editing: { hazard, x: hazard.x, y: hazard.y } });
      else if (suggestion) store.view({ editing: { hazard: null, x: suggestion.x, y: suggestion.y, suggestion } });
    }
  }

  const zoom = (factor: number, sx = canvas.width / 2, sy = canvas.height / 2) => {
    const [wx, wy] = toWorld(frame!, sx, sy);
    frame!.scale *= factor;
    userMoved = true;
    frame!.ox = wx - sx / frame!.scale;
    frame!.oy = wy + sy / frame!.scale;
    draw();
  };
  canvas.addEventListener("wheel", (e) => { e.preventDefault(); zoom(Math.exp(-e.deltaY * 0.0015), ...local(e)); },
    { passive: false });
  canvas.addEventListener("keydown", (e) => {
    const step = 40 / frame!.scale;
    const moves: Record<string, [number, number]> = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, step], ArrowDown: [0, -step] };
    if (moves[e.key]) { frame!.ox += moves[e.key][0]; frame!.oy += moves[e.key][1]; userMoved = true; draw(); e.preventDefault(); }
    else if (e.key === "+" || e.key === "=") zoom(1.25);
    else if (e.key === "-") zoom(0.8);
  });

  const observer = new ResizeObserver(resize);
  observer.observe(wrap);
  const unsubscribe = store.subscribe((state) => {
    if (!state.view) return;
    view = state.view;
    draw();
    showReadout(); // e.g. when the heights arrive after the cursor
  });
  const unsubscribeClock = playback.subscribe((p, reason) => {
    if (reason === "seek") centreOn(p.s);
    draw();
  });
  resize();
  return { dispose: () => { unsubscribe(); unsubscribeClock(); previewer.stop(); observer.disconnect(); wrap.remove(); } };
}
