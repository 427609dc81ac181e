// The campaign's traverse on the overhead view: every executed drive on the terrain (of every plan) as
// a thin teal dotted line, labelled "plan name · sol N" at its end, under the plan's own path.
import Feature from "ol/Feature";
import LineString from "ol/geom/LineString";
import VectorLayer from "ol/layer/Vector";
import VectorSource from "ol/source/Vector";
import type { FeatureLike } from "ol/Feature";
import { Fill, Stroke, Style, Text } from "ol/style";
import Point from "ol/geom/Point";
import type { TraverseTrack } from "../../api/client";
import { traverseLabel } from "../../state/drives";

export const TRAVERSE_COLOUR = "#4dd0e1";

const line = new Style({ stroke: new Stroke({ color: TRAVERSE_COLOUR, width: 2, lineDash: [1, 5], lineCap: "round" }) });

function style(feature: FeatureLike): Style[] {
  const label = feature.get("label") as string | undefined;
  // The label at the track's end, where the next sol starts: text on a dark halo, readable on any ortho.
  return [line, ...(label ? [new Style({
    geometry: (f) => new Point((f.getGeometry() as LineString).getLastCoordinate()),
    text: new Text({ text: label, font: "12px system-ui, sans-serif", offsetX: 10, textAlign: "left", fill: new Fill({ color: TRAVERSE_COLOUR }),
      stroke: new Stroke({ color: "#140c0a", width: 3 }), overflow: true }),
  })] : [])];
}

export class TraverseLayer {
  readonly source = new VectorSource();
  readonly layer = new VectorLayer({ source: this.source, style, declutter: true, updateWhileAnimating: true,
    updateWhileInteracting: true });

  sync(tracks: TraverseTrack[]): void {
    this.source.clear();
    this.source.addFeatures(tracks.filter((t) => t.x.length > 1).map((t) => new Feature({
      geometry: new LineString(t.x.map((x, i) => [x, t.y[i]])), label: traverseLabel(t), drive: t.drive_id })));
  }
}
