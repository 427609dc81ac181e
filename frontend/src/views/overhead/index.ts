// The overhead view: the terrain imagery from above (tiles of the terrain's own TileMatrixSet, or
// the single overhead image until the terrain has tiles) with hazards, suggestions, the coloured
// path, waypoints and the rover marker as OpenLayers vector layers, and the editing gestures as
// OpenLayers interactions. It mounts into an element, follows the store and the playback clock,
// and never calls another view; dispose() takes the map down.
import "ol/ol.css";
import type Layer from "ol/layer/Layer";
import TileSource from "ol/source/Tile";
import { containsCoordinate } from "ol/extent";
import type { PlanContext } from "../../state/context";
import { markRecoloured } from "../../state/perf";
import { pointAt } from "../../state/samples";
import { el, Panel } from "../../ui/dom";
import { addEditing } from "./interactions";
import { OverheadLayers } from "./layers";
import { createMap, fitTerrain, terrainProjection } from "./map";
import { mountReadout } from "./readout";
import { finestResolution, staticLayer, tiledLayer } from "./tiles";

export function mountOverhead(root: HTMLElement, ctx: PlanContext): Panel {
  const { api, store, playback } = ctx;
  let view = store.get().view!;
  const terrain = view.terrain;
  const tiles = terrain.tiles;
  // The map's element is what people and tests see as the view: its box is the map's canvas.
  const target = el("div", { class: "map", tabindex: "0", role: "img", "aria-label": "Overhead view of the terrain" });
  const readout = el("div", { class: "readout", "data-testid": "cursor-readout" }, "move over the terrain");
  const wrap = el("div", { class: "overhead", "data-testid": "overhead-view", "data-ready": "false" }, target, readout);
  root.append(wrap);

  const projection = terrainProjection(terrain);
  const map = createMap(target, projection, finestResolution(terrain));
  const layers = new OverheadLayers();
  for (const l of layers.layers) map.addLayer(l);
  // Counters for tests and benchmarks (benchmarks/bench_mission_web.py): frames drawn (`data-frames`), complete
  // renders with every tile loaded (`data-render-complete`), image tiles in flight and loaded
  // (`data-tiles-loading`, `data-tiles-loaded`) and the view's metres per pixel (`data-resolution`).
  let frames = 0, completes = 0, loading = 0, loaded = 0;
  Object.assign(wrap.dataset, { frames: "0", renderComplete: "0", tilesLoading: "0", tilesLoaded: "0" });
  map.on("postrender", () => { wrap.dataset.frames = String(++frames); });
  map.on("rendercomplete", () => { wrap.dataset.renderComplete = String(++completes); });
  map.on("moveend", () => { wrap.dataset.resolution = String(map.getView().getResolution()); });
  function countTiles(layer: Layer) {
    const source = layer.getSource();
    if (!(source instanceof TileSource)) return;
    const show = () => { wrap.dataset.tilesLoading = String(loading); wrap.dataset.tilesLoaded = String(loaded); };
    source.on("tileloadstart", () => { loading++; show(); });
    source.on(["tileloadend", "tileloaderror"], () => { loading = Math.max(0, loading - 1); loaded++; show(); });
  }
  // The imagery from the first frame: the tiles on the TileMatrixSet that came with the plan, else
  // (no tiles yet, or no tile matrix set) the single image.
  let grid: Layer | null = null;
  try { grid = tiles && view.tms ? tiledLayer(terrain, tiles, view.tms, projection) : null; } catch { grid = null; }
  const base: Layer = grid ?? staticLayer(api, terrain, projection);
  countTiles(base);
  map.getLayers().insertAt(0, base);

  // Until the user pans or zooms, the terrain stays fitted into the view, whatever its size.
  let userMoved = false, fitting = false;
  const fit = () => { fitting = true; fitTerrain(map); fitting = false; };
  const moved = () => { if (!fitting) userMoved = true; };
  map.getView().on(["change:center", "change:resolution"], moved);
  const observer = new ResizeObserver(() => { map.updateSize(); if (!userMoved) fit(); });
  observer.observe(target);
  map.updateSize();
  fit();

  const editing = addEditing(map, layers, ctx);
  const disposeReadout = mountReadout(map, readout, layers, api, store);

  // Ready once the imagery and the data are drawn: the first complete frame with the base layer
  // loaded and the path simulated (or nothing to simulate). A new simulation on the path closes
  // the edit's recolouring measure in the frame that draws it.
  let recolourPending = false;
  map.on("rendercomplete", () => {
    if (wrap.dataset.ready !== "true" && (view.simulation || view.waypoints.length < 2)) {
      wrap.dataset.ready = "true";
      performance.measure("wits:plan-open", "wits:plan-open-start");
    }
  });
  map.on("postrender", () => { if (recolourPending) { recolourPending = false; markRecoloured(); } });


  let drawnSimulation: unknown = null;
  const sync = () => {
    layers.sync(view);
    layers.setMarker(view, view.simulation?.samples ? playback.get().s : null);
    editing.setMode(view.mode);
    if (view.simulation !== drawnSimulation) { drawnSimulation = view.simulation; recolourPending = true; map.render(); }
  };
  const unsubscribe = store.subscribe((state) => { if (state.view) { view = state.view; sync(); } });
  const unsubscribeClock = playback.subscribe((p, reason) => {
    layers.setMarker(view, view.simulation?.samples ? p.s : null);
    if (reason !== "seek") return;
    // A seek to a place out of sight brings it to the centre; one in sight leaves the view alone.
    const at = pointAt(view.simulation?.samples, p.s);
    const extent = map.getView().calculateExtent(map.getSize());
    if (at && !containsCoordinate(extent, at)) map.getView().setCenter(at);
  });
  sync();
  return {
    dispose: () => {
      unsubscribe();
      unsubscribeClock();
      observer.disconnect();
      editing.dispose();
      disposeReadout();
      map.setTarget(undefined);
      map.dispose();
      wrap.remove();
    },
  };
}
