// Counters on the overhead view's element, for tests and benchmarks (benchmarks/bench_mission_web.py):
// frames drawn (`data-frames`), complete renders with every tile loaded (`data-render-complete`),
// image tiles in flight and loaded (`data-tiles-loading`, `data-tiles-loaded`) and the view's
// metres per screen pixel after the last move (`data-resolution`).
import type Map from "ol/Map";
import type Layer from "ol/layer/Layer";
import TileSource from "ol/source/Tile";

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
