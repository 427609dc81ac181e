// The overhead view: the terrain imagery from above (tiles of the terrain's own TileMatrixSet, or
// the single overhead image until the terrain has tiles) with hazards, suggestions, the coloured
// path, waypoints and the rover marker as OpenLayers vector layers, and the editing gestures as
// OpenLayers interactions. It mounts into an element, follows the store and the playback clock,
// and never calls another view; dispose() takes the map down. The rules live in small modules
// (gestures.ts, redraw.ts, viewport.ts); this is the wiring.
import "ol/ol.css";
import type { PlanContext } from "../../state/context";
import { markRecoloured } from "../../state/perf";
import { pointAt } from "../../state/samples";
import { el, Panel } from "../../ui/dom";
import { mountColleagues } from "./colleagues";
import { mountExecuted } from "./executed";
import { addEditing } from "./interactions";
import { OverheadLayers } from "./layers";
import { routeFrame } from "./framing";
import { countRenders, createMap, keepFitted, terrainBounds, terrainProjection } from "./map";
import { mountReadout } from "./readout";
import { hasItsData } from "./redraw";
import { baseLayer, finestResolution } from "./tiles";
import { centreAfterSeek } from "./viewport";

export function mountOverhead(root: HTMLElement, ctx: PlanContext): Panel {
  const { api, store, playback } = ctx;
  let view = store.get().view!;
  // The map's element is what people and tests see as the view: its box is the map's canvas.
  const target = el("div", { class: "map", tabindex: "0", role: "img", "aria-label": "Overhead view of the terrain",
    "aria-keyshortcuts": "Enter ArrowUp ArrowDown ArrowLeft ArrowRight + -",
    "aria-description": "arrow keys pan, + and - zoom; in Add hazard or Add waypoints mode Enter acts at the centre" });
  const readout = el("div", { class: "readout", "data-testid": "cursor-readout" }, "move over the terrain");
  const wrap = el("div", { class: "overhead", "data-testid": "overhead-view", "data-ready": "false" }, target, readout);
  root.append(wrap);

  const projection = terrainProjection(view.terrain);
  const map = createMap(target, projection, finestResolution(view.terrain));
  const layers = new OverheadLayers();
  for (const l of layers.layers) map.addLayer(l);
  const base = baseLayer(api, view.terrain, view.tms, projection);
  countRenders(map, base, wrap);
  map.getLayers().insertAt(0, base);
  // Opened at the plan's route (framing.ts), the whole terrain when it has none.
  const stopFitting = keepFitted(map, target, routeFrame(view.waypoints, view.hazards, terrainBounds(view.terrain)));
  // A past revision is only shown: no gesture edits it.
  const editing = view.readOnly ? { setMode: () => {}, dispose: () => {} } : addEditing(map, layers, ctx);
  const disposeReadout = mountReadout(map, readout, layers, ctx);
  const disposeColleagues = mountColleagues(map, ctx);
  const disposeExecuted = mountExecuted(map, wrap, ctx); // the drives: executed track, prediction, traverse

  // Ready once the imagery and the data are drawn: the first complete frame with the base layer
  // loaded and the path simulated (or nothing to simulate). A new simulation on the path closes
  // the edit's recolouring measure in the frame that draws it.
  let recolourPending = false;
  map.on("rendercomplete", () => {
    if (wrap.dataset.ready === "true" || !hasItsData(view)) return;
    wrap.dataset.ready = "true";
    performance.measure("wits:plan-open", "wits:plan-open-start");
  });
  map.on("postrender", () => { if (recolourPending) { recolourPending = false; markRecoloured(); } });

  const marker = (s: number) => layers.setMarker(view, view.simulation?.samples ? s : null);
  const sync = () => {
    const redraw = layers.sync(view);
    marker(playback.get().s);
    editing.setMode(view.mode);
    if (redraw.recolour) { recolourPending = true; map.render(); }
  };
  const unsubscribe = store.subscribe((state) => { if (state.view) { view = state.view; sync(); } });
  const unsubscribeClock = playback.subscribe((p, reason) => {
    marker(p.s);
    const centre = reason === "seek" ? centreAfterSeek(map.getView().calculateExtent(map.getSize()),
      pointAt(view.simulation?.samples, p.s)) : null;
    if (centre) map.getView().setCenter(centre);
  });
  sync();
  return {
    dispose: () => {
      unsubscribe();
      unsubscribeClock();
      stopFitting();
      editing.dispose();
      disposeReadout();
      disposeColleagues();
      disposeExecuted();
      map.setTarget(undefined);
      map.dispose();
      wrap.remove();
    },
  };
}
