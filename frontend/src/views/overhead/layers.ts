// The vector layers of the overhead view, kept in step with the store's plan view: hazards,
// suggestions (dashed), the path coloured by span, the repair ghost path, the waypoints with their
// turn rings, and the rover marker. Features are updated in place, never replaced while they exist,
// because the editing interactions hold the feature being dragged; a geometry that already equals
// the store's (as during a drag, where the store follows the geometry) is left alone.
import Feature from "ol/Feature";
import Circle from "ol/geom/Circle";
import LineString from "ol/geom/LineString";
import Point from "ol/geom/Point";
import VectorLayer from "ol/layer/Vector";
import VectorSource from "ol/source/Vector";
import type { StyleLike } from "ol/style/Style";
import type { Hazard, Suggestion } from "../../api/client";
import { angleAt, pointAt } from "../../state/samples";
import type { PlanView } from "../../state/store";
import { type Drawn, drawnOf, type Redraw, redrawFor } from "./redraw";
import { pathSpans, turnClasses } from "./spans";
import { blockedStyle, ghostStyle, hazardStyle, markerStyle, pathStyle, suggestionStyle, waypointStyle } from "./styles";

const sameXY = (a: number[], b: number[]) => a.length === b.length && a.every((v, i) => v === b[i]);

function vectorLayer(source: VectorSource, style: StyleLike): VectorLayer<VectorSource> {
  // A few hundred features at most: cheap enough to redraw at every frame of a pan or zoom.
  return new VectorLayer({ source, style, updateWhileAnimating: true, updateWhileInteracting: true });
}

export class OverheadLayers {
  readonly hazards = new VectorSource<Feature<Circle>>();
  readonly suggestions = new VectorSource<Feature<Circle>>();
  readonly path = new VectorSource();
  readonly proposal = new VectorSource();
  readonly waypoints = new VectorSource<Feature<Point>>();
  readonly marker = new VectorSource();
  /** The waypoint polyline the Modify interaction inserts into; it is not drawn (the path is). */
  readonly route = new Feature(new LineString([]));
  readonly hazardLayer = vectorLayer(this.hazards, hazardStyle);
  readonly suggestionLayer = vectorLayer(this.suggestions, suggestionStyle);
  readonly waypointLayer = vectorLayer(this.waypoints, waypointStyle);
  readonly layers = [this.hazardLayer, this.suggestionLayer, vectorLayer(this.path, pathStyle),
    vectorLayer(this.proposal, (f) => (f.getGeometry()?.getType() === "Point" ? blockedStyle : ghostStyle)),
    this.waypointLayer, vectorLayer(this.marker, markerStyle)];
  private drawn: Drawn | null = null;

  /** Redraw what changed in ``view`` since the last sync (redraw.ts decides), and say what it was. */
  sync(view: PlanView): Redraw {
    const redraw = redrawFor(this.drawn, view);
    this.drawn = drawnOf(view);
    if (redraw.hazards) this.syncHazards(view.hazards);
    if (redraw.suggestions) {
      this.suggestions.clear();
      this.suggestions.addFeatures(view.suggestions.map((s: Suggestion) =>
        new Feature({ geometry: new Circle([s.x, s.y], s.radius), suggestion: s })));
    }
    if (redraw.proposal) {
      this.proposal.clear();
      const p = view.proposal;
      if (p?.ok && p.waypoints.length > 1) this.proposal.addFeature(new Feature(new LineString(p.waypoints.map((w) => [w.x, w.y]))));
      else if (p?.blocked_at) this.proposal.addFeature(new Feature(new Point([p.blocked_at.x, p.blocked_at.y])));
    }
    if (redraw.path) this.syncPath(view);
    if (redraw.waypoints) this.syncWaypoints(view);
    return redraw;
  }

  /** The rover's marker at distance ``s`` along the simulated path (none before a simulation). */
  setMarker(view: PlanView, s: number | null): void {
    const columns = view.simulation?.samples;
    const at = s === null ? null : pointAt(columns, s);
    if (!at || !columns) { this.marker.clear(); return; }
    const heading = angleAt(columns, "heading_deg", s!) ?? 0;
    const feature = this.marker.getFeatures()[0];
    if (feature) { (feature.getGeometry() as Point).setCoordinates(at); feature.set("heading", heading); }
    else this.marker.addFeature(new Feature({ geometry: new Point(at), heading }));
  }

  private syncHazards(hazards: Hazard[]): void {
    const byId = new Map(this.hazards.getFeatures().map((f) => [f.get("hazard").id as number, f]));
    for (const h of hazards) {
      const f = byId.get(h.id);
      byId.delete(h.id);
      if (!f) { this.hazards.addFeature(new Feature({ geometry: new Circle([h.x, h.y], h.radius), hazard: h, radius: h.radius })); continue; }
      const g = f.getGeometry()!;
      if (!sameXY(g.getCenter(), [h.x, h.y]) || g.getRadius() !== h.radius) g.setCenterAndRadius([h.x, h.y], h.radius);
      f.setProperties({ hazard: h, radius: h.radius });
    }
    for (const gone of byId.values()) this.hazards.removeFeature(gone);
  }

  private syncPath(view: PlanView): void {
    this.path.clear();
    const spans = pathSpans(view.simulation);
    if (spans.length) this.path.addFeatures(spans.map((s) => new Feature({ geometry: new LineString(s.coordinates), class: s.class })));
    else if (view.waypoints.length > 1) this.path.addFeature(new Feature(new LineString(view.waypoints.map((w) => [w.x, w.y]))));
  }

  private syncWaypoints(view: PlanView): void {
    const coords = view.waypoints.map((w) => [w.x, w.y]);
    const line = this.route.getGeometry()!;
    if (!sameXY(line.getFlatCoordinates(), coords.flat())) line.setCoordinates(coords);
    const turns = turnClasses(view.simulation);
    const features = this.waypoints.getFeatures().sort((a, b) => a.get("index") - b.get("index"));
    coords.forEach((c, index) => {
      const f = features[index];
      if (!f) { this.waypoints.addFeature(new Feature({ geometry: new Point(c), index, turn: turns.get(index) })); return; }
      if (!sameXY(f.getGeometry()!.getCoordinates(), c)) f.getGeometry()!.setCoordinates(c);
      if (f.get("turn") !== turns.get(index)) f.set("turn", turns.get(index));
    });
    for (const extra of features.slice(coords.length)) this.waypoints.removeFeature(extra);
  }
}
