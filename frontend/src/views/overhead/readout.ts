// The cursor readout under the map: the pointer's terrain coordinates at once, and the height there
// at the DEM's full resolution from the server's point query (one request in flight, for the newest
// position; the decimated height grid answers where the server has no point query). The map's
// tooltip names the hazard or suggestion under the pointer, and the cursor says what a press grabs.
import type Map from "ol/Map";
import { unByKey } from "ol/Observable";
import { heightAt, PointHeights } from "../../state/heights";
import type { PlanContext } from "../../state/context";
import type { OverheadLayers } from "./layers";

const format = (x: number, y: number, z: number | null | undefined) =>
  `x ${x.toFixed(2)} m, y ${y.toFixed(2)} m, z ${z === undefined ? "…" : z === null ? "—" : `${z.toFixed(2)} m`}`;

export function mountReadout(map: Map, readout: HTMLElement, layers: OverheadLayers, { api, store }: PlanContext): () => void {
  const target = map.getTargetElement() as HTMLElement;
  const terrainId = store.get().view!.terrain.id;
  const grid = (x: number, y: number) => heightAt(store.get().view?.heights ?? null, x, y);
  let cursor: [number, number] | null = null;
  const heights = new PointHeights((x, y) => api.height(terrainId, x, y), grid, (x, y, z) => {
    if (cursor && cursor[0] === x && cursor[1] === y) readout.textContent = format(x, y, z);
  });

  const onMove = map.on("pointermove", (e) => {
    if (e.dragging) return;
    const [x, y] = e.coordinate;
    cursor = [x, y];
    readout.textContent = format(x, y, undefined);
    heights.ask(x, y);
    const hit = map.forEachFeatureAtPixel(e.pixel, (f) => f, {
      hitTolerance: 4, layerFilter: (l) => l === layers.hazardLayer || l === layers.suggestionLayer || l === layers.waypointLayer });
    const hazard = hit?.get("hazard"), suggestion = hit?.get("suggestion");
    target.title = hazard ? hazard.comment || "hazard" : suggestion ? `suggested: ${suggestion.comment}` : "";
    target.style.cursor = hit?.get("index") !== undefined && store.get().view?.mode !== "hazard" ? "move" : "crosshair";
  });
  const onLeave = () => { target.title = ""; };
  target.addEventListener("pointerleave", onLeave);
  return () => {
    heights.dispose();
    unByKey(onMove);
    target.removeEventListener("pointerleave", onLeave);
  };
}
