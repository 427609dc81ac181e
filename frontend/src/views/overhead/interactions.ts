// The editing gestures (gestures.ts) fed by OpenLayers interactions, each ending in one command of
// state/commands.ts:
// - Add hazard: Draw (a point) opens the Hazard window at the click;
// - Add waypoints: Draw appends; Modify on the waypoint polyline inserts on a segment (and drags
//   the new waypoint on if the button stays down), Alt+click on a waypoint deletes it;
// - any mode but Add hazard: Translate drags a waypoint;
// - pan mode: Modify on the hazard circles drags a rim (radius) or a centre (position); Select
//   opens the window of the hazard or suggestion clicked.
// What each does (the draft while dragging, presence, the one command at the drop) is editing.ts;
// this file only turns OpenLayers' events into its calls.
import type Map from "ol/Map";
import Collection from "ol/Collection";
import type Feature from "ol/Feature";
import { click } from "ol/events/condition";
import type Circle from "ol/geom/Circle";
import type LineString from "ol/geom/LineString";
import type OlPoint from "ol/geom/Point";
import type Interaction from "ol/interaction/Interaction";
import Draw from "ol/interaction/Draw";
import Modify from "ol/interaction/Modify";
import Select from "ol/interaction/Select";
import Translate from "ol/interaction/Translate";
import Style from "ol/style/Style";
import type { Hazard } from "../../api/client";
import { editHazard, editWaypoints } from "../../state/commands";
import type { PlanContext } from "../../state/context";
import { Previewer } from "../../state/preview";
import type { Mode } from "../../state/store";
import { EditSession } from "./editing";
import { type GestureName, isActive } from "./gestures";
import type { OverheadLayers } from "./layers";
import { insertHintStyle } from "./styles";

const lineXY = (f: Feature<LineString>) => f.getGeometry()!.getCoordinates().map(([x, y]) => ({ x, y }));
const pointXY = (f: Feature) => { const [x, y] = (f.getGeometry() as OlPoint).getCoordinates(); return { x, y }; };
const circleOf = (f: Feature<Circle>) => {
  const g = f.getGeometry()!;
  const [x, y] = g.getCenter();
  return { x, y, radius: g.getRadius() };
};

/** Add the interactions to ``map``; ``setMode`` switches them with the store's mode. */
export function addEditing(map: Map, layers: OverheadLayers, ctx: PlanContext): {
  setMode: (mode: Mode) => void; dispose: () => void } {
  const { api, store, history } = ctx;
  const previewer = new Previewer(api, store);
  const edit = new EditSession(store, {
    preview: (draft) => previewer.show(draft), stopPreview: () => previewer.stop(), report: (c) => ctx.presence.report(c),
    saveWaypoints: (e, version) => void history.run(editWaypoints(ctx, () => e.after, e.before, version)),
    append: (at) => void history.run(editWaypoints(ctx, (list) => [...list, at])),
    saveHazard: (e) => void history.run(editHazard(ctx, e.id, e.after, e.before, e.version)),
  });

  // A click in Add hazard or Add waypoints mode; nothing is drawn: the store shows the result.
  const draw = new Draw({ type: "Point", style: new Style({}), stopClick: true });
  draw.on("drawend", (e) => edit.clickAt(pointXY(e.feature)));
  // The keyboard's click: Enter (or Space) on the focused map acts at its centre, which the arrow
  // keys move (OpenLayers' keyboard pan); the Hazard window then takes typed coordinates as well.
  const target = map.getTargetElement()!;
  const onKey = (e: KeyboardEvent) => {
    const c = map.getView().getCenter();
    if (edit.key(e.key, c ? { x: c[0], y: c[1] } : null)) e.preventDefault();
  };
  target.addEventListener("keydown", onKey);

  const select = new Select({ layers: [layers.hazardLayer, layers.suggestionLayer], condition: click, style: null, hitTolerance: 4 });
  select.on("select", (e) => {
    const f = e.selected[0];
    select.getFeatures().clear();
    edit.select(f?.get("hazard"), f?.get("suggestion"));
  });

  const rims = new Modify({ source: layers.hazards, pixelTolerance: 8, style: insertHintStyle, deleteCondition: () => false });
  rims.on("modifystart", (e) => {
    const f = e.features.item(0) as Feature<Circle>;
    const hazard = f.get("hazard") as Hazard;
    edit.rimStart(hazard);
    const follow = () => edit.rimMove(hazard.id, circleOf(f));
    f.getGeometry()!.on("change", follow);
    rims.once("modifyend", () => f.getGeometry()!.un("change", follow));
  });
  rims.on("modifyend", (e) => edit.rimEnd(circleOf(e.features.item(0) as Feature<Circle>)));

  const insert = new Modify({ features: new Collection([layers.route]), pixelTolerance: 8, style: insertHintStyle });
  const followRoute = () => edit.routeMove(lineXY(layers.route));
  layers.route.getGeometry()!.on("change", followRoute);
  insert.on("modifystart", () => edit.routeStart());
  insert.on("modifyend", () => edit.routeEnd(lineXY(layers.route)));

  const translate = new Translate({ layers: [layers.waypointLayer], hitTolerance: 4 });
  translate.on("translatestart", (e) => edit.waypointStart(e.features.item(0).get("index")));
  translate.on("translating", (e) => edit.waypointMove(pointXY(e.features.item(0))));
  translate.on("translateend", (e) => edit.waypointEnd(pointXY(e.features.item(0))));

  // Added in this order, handled in the reverse one: a press on a waypoint is a drag of it before
  // it can be an insertion, a rim drag or a new point, and a click that did nothing else selects.
  const all: [GestureName, Interaction][] = [["click", draw], ["select", select], ["rims", rims], ["insert", insert],
    ["translate", translate]];
  for (const [, i] of all) map.addInteraction(i);
  return {
    setMode: (mode) => { for (const [name, i] of all) i.setActive(isActive(name, mode)); },
    dispose: () => {
      previewer.stop();
      target.removeEventListener("keydown", onKey);
      layers.route.getGeometry()!.un("change", followRoute);
      for (const [, i] of all) map.removeInteraction(i);
    },
  };
}
