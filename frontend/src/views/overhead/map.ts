// The overhead map in the terrain's own planar frame: an OpenLayers projection named after the
// terrain with its bounds as extent (nothing is ever transformed to longitude/latitude, so no proj4),
// a north-up view without rotation from the whole terrain down to 4× beyond the finest pixel, the
// scale bar and a north arrow. The keyboard pans and zooms while the map has focus.
import Map from "ol/Map";
import type Layer from "ol/layer/Layer";
import TileSource from "ol/source/Tile";
import View from "ol/View";
import Control from "ol/control/Control";
import ScaleLine from "ol/control/ScaleLine";
import { defaults as defaultInteractions } from "ol/interaction/defaults";
import Projection from "ol/proj/Projection";
import type { TerrainOut } from "../../api/client";
import { FitUntilMoved } from "./viewport";

export type Extent = [number, number, number, number];

export const terrainBounds = (t: TerrainOut) => t.info.bounds as Extent;

/** The terrain's own frame, named after its content version (a new version is another frame). */
export function terrainProjection(t: TerrainOut): Projection {
  return new Projection({ code: `wits:terrain-${t.id}-${t.version}`, units: "m", extent: terrainBounds(t) });
}

/** North is always up: a fixed arrow (the view never rotates). */
function northArrow(): Control {
  const element = document.createElement("div");
  element.className = "north-arrow ol-unselectable";
  element.setAttribute("aria-hidden", "true");
  element.textContent = "N";
  return new Control({ element });
}

/**
 * The map in ``target``; ``finest`` is the finest resolution of the imagery (metres per pixel):
 * the view zooms to a quarter of it (overzoom) and out until the whole terrain is a small square.
 */
export function createMap(target: HTMLElement, projection: Projection, finest: number): Map {
  const [x0, y0, x1, y1] = projection.getExtent() as Extent;
  const view = new View({
    projection,
    center: [(x0 + x1) / 2, (y0 + y1) / 2],
    resolution: Math.max(x1 - x0, y1 - y0) / 512,
    minResolution: finest / 4,
    maxResolution: Math.max(x1 - x0, y1 - y0) / 64,
    enableRotation: false,
    // Only the centre stays on the terrain, so the whole terrain can be fitted into any box.
    extent: [x0, y0, x1, y1],
    constrainOnlyCenter: true,
    smoothResolutionConstraint: false,
  });
  return new Map({
    target,
    view,
    keyboardEventTarget: target,
    controls: [new ScaleLine({ units: "metric", minWidth: 80 }), northArrow()],
    // No rotation, and no double-click zoom: a second click adds a waypoint, it must not zoom.
    interactions: defaultInteractions({ altShiftDragRotate: false, pinchRotate: false, doubleClickZoom: false }),
  });
}

/** Fit ``extent`` into the map, centred (exactly: no snapping to a zoom level). */
export function fitExtent(map: Map, extent: Extent): void {
  const size = map.getSize();
  if (!size || !size[0] || !size[1]) return;
  map.getView().fit(extent, { size, padding: [0, 0, 0, 0] });
}

/** Keep the map sized to its element, and ``extent`` (the route's frame, or the whole terrain,
 * framing.ts) fitted until the user moves the view. */
export function keepFitted(map: Map, target: HTMLElement, extent: Extent): () => void {
  const policy = new FitUntilMoved();
  const fit = () => policy.fit(() => fitExtent(map, extent));
  map.getView().on(["change:center", "change:resolution"], () => policy.moved());
  const observer = new ResizeObserver(() => { map.updateSize(); fit(); });
  observer.observe(target);
  map.updateSize();
  fit();
  return () => observer.disconnect();
}

/**
 * Counters on the overhead view's element, for tests and benchmarks (benchmarks/bench_mission_web.py):
 * frames drawn (`data-frames`), complete renders with every tile loaded (`data-render-complete`),
 * image tiles in flight and loaded (`data-tiles-loading`, `data-tiles-loaded`) and the view's
 * metres per screen pixel after the last move (`data-resolution`).
 */
export function countRenders(map: Map, base: Layer, element: HTMLElement): void {
  let frames = 0, completes = 0, loading = 0, loaded = 0;
  Object.assign(element.dataset, { frames: "0", renderComplete: "0", tilesLoading: "0", tilesLoaded: "0" });
  map.on("postrender", () => { element.dataset.frames = String(++frames); });
  map.on("rendercomplete", () => { element.dataset.renderComplete = String(++completes); });
  map.on("moveend", () => { element.dataset.resolution = String(map.getView().getResolution()); });
  const source = base.getSource();
  if (!(source instanceof TileSource)) return; // the single image: no tiles to count
  const show = () => { element.dataset.tilesLoading = String(loading); element.dataset.tilesLoaded = String(loaded); };
  source.on("tileloadstart", () => { loading++; show(); });
  source.on(["tileloadend", "tileloaderror"], () => { loading = Math.max(0, loading - 1); loaded++; show(); });
}
