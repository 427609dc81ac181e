// What the rover really did, on the overhead view: the selected drive's executed track beside the
// planned path (violet, dashed, narrower than the path), the predicted position at each waypoint with its 95 %
// uncertainty ellipse (white), and the terrain's traverse (every executed drive, teal dotted, labelled
// "plan · sol N"; traverse.ts), with a legend and a Traverse toggle over the map's top left. All from the
// store's drives slice (state/drives.ts): nothing here asks the server.
import Feature from "ol/Feature";
import LineString from "ol/geom/LineString";
import Point from "ol/geom/Point";
import Polygon from "ol/geom/Polygon";
import VectorLayer from "ol/layer/Vector";
import type Map from "ol/Map";
import VectorSource from "ol/source/Vector";
import { Fill, RegularShape, Stroke, Style } from "ol/style";
import type { PlanContext } from "../../state/context";
import { type DriveSlice, ellipseRing, trackOf } from "../../state/drives";
import { el } from "../../ui/dom";
import { CLASS_COLOURS } from "../../ui/colours";
import { TraverseLayer, TRAVERSE_COLOUR } from "./traverse";

export const EXECUTED_COLOUR = "#e040fb";
const PREDICTED = "#ffffff";

// Narrower than the path (4 px) and dashed: where the two coincide the path's colour shows beside and
// between the dashes, so neither hides the other.
const trackStyle = [new Style({ stroke: new Stroke({ color: EXECUTED_COLOUR, width: 2.5, lineDash: [9, 5], lineCap: "butt" }) })];
const ellipseStyle = new Style({ fill: new Fill({ color: "rgba(255, 255, 255, 0.12)" }),
  stroke: new Stroke({ color: PREDICTED, width: 1.5, lineDash: [4, 3] }) });
const predictedStyle = new Style({ image: new RegularShape({ points: 4, radius: 6, radius2: 0, angle: Math.PI / 4,
  stroke: new Stroke({ color: PREDICTED, width: 2 }) }) });
const endStyle = new Style({ image: new RegularShape({ points: 3, radius: 7, fill: new Fill({ color: EXECUTED_COLOUR }),
  stroke: new Stroke({ color: "#140c0a", width: 1.5 }) }) });

const layer = (source: VectorSource, style: Style | Style[] | ((f: unknown) => Style)) =>
  new VectorLayer({ source, style: style as Style, updateWhileAnimating: true, updateWhileInteracting: true });

/** Mount the layers on ``map`` and the legend into ``wrap``; returns the dispose function. */
export function mountExecuted(map: Map, wrap: HTMLElement, { store }: PlanContext): () => void {
  const track = new VectorSource(), predicted = new VectorSource();
  const traverse = new TraverseLayer();
  const layers = [layer(predicted, (f) => ((f as Feature).getGeometry()?.getType() === "Point" ? predictedStyle : ellipseStyle)),
    layer(track, (f) => ((f as Feature).getGeometry()?.getType() === "Point" ? endStyle : trackStyle) as unknown as Style)];
  map.getLayers().insertAt(1, traverse.layer); // under the path: it is the campaign's background
  for (const l of layers) map.addLayer(l);

  const toggle = el("button", { type: "button", class: "secondary", "aria-pressed": "true" }, "Traverse");
  const item = (cls: string, colour: string, text: string) =>
    el("li", {}, el("span", { class: `swatch ${cls}`, style: `--c:${colour}` }), text);
  const legend = el("ul", { class: "legend map-legend", "aria-label": "Map legend" },
    item("solid", CLASS_COLOURS.safe, "planned path"), item("dashed-c", EXECUTED_COLOUR, "executed"),
    item("ring", PREDICTED, "predicted, 95 %"), item("dotted-c", TRAVERSE_COLOUR, "traverse"));
  const box = el("div", { class: "map-drives", hidden: "" }, legend, toggle);
  wrap.append(box); // beside the map, not in it: its keys (Enter adds a waypoint) stay the map's
  toggle.addEventListener("click", () => {
    const on = toggle.getAttribute("aria-pressed") !== "true";
    toggle.setAttribute("aria-pressed", String(on));
    traverse.layer.setVisible(on);
    wrap.dataset.traverseShown = String(on);
  });

  let drawn: unknown[] = [];
  const sync = () => {
    const d: DriveSlice | undefined = store.get().view?.drives;
    box.hidden = !d || (!d.list.length && !d.traverse.length);
    const key = [d?.detail, d?.prediction, d?.traverse];
    if (key.every((v, i) => v === drawn[i])) return;
    drawn = key;
    track.clear();
    const points = trackOf(d?.detail ?? null);
    if (points.length > 1) {
      track.addFeature(new Feature(new LineString(points.map((p) => [p.x, p.y]))));
      const end = points[points.length - 1];
      track.addFeature(new Feature(new Point([end.x, end.y])));
    }
    predicted.clear();
    for (const w of d?.prediction?.waypoints ?? []) {
      const c = { x: w.predicted.x, y: w.predicted.y };
      if (w.ellipse.semi_major_m > 0) {
        predicted.addFeature(new Feature(new Polygon([ellipseRing(c, w.ellipse.semi_major_m, w.ellipse.semi_minor_m,
          w.ellipse.major_heading_deg)])));
      }
      predicted.addFeature(new Feature(new Point([c.x, c.y])));
    }
    traverse.sync(d?.traverse ?? []);
    wrap.dataset.executedPoints = String(points.length);
    wrap.dataset.predicted = String(d?.prediction?.waypoints.length ?? 0);
    wrap.dataset.traverse = String(d?.traverse.length ?? 0);
  };
  const unsubscribe = store.subscribe(sync);
  sync();
  return () => {
    unsubscribe();
    for (const l of [...layers, traverse.layer]) { map.removeLayer(l); l.getSource()?.clear(); }
    box.remove();
  };
}
