// The editing gestures as OpenLayers interactions, each ending in one command of state/commands.ts:
// - Add hazard: Draw (a point) opens the Hazard window at the click;
// - Add waypoints: Draw appends; Modify on the waypoint polyline inserts on a segment (and drags
//   the new waypoint on if the button stays down), Alt+click on a waypoint deletes it;
// - any mode but Add hazard: Translate drags a waypoint;
// - pan mode: Modify on the hazard circles drags a rim (radius) or a centre (position); Select
//   opens the window of the hazard or suggestion clicked.
// While something is dragged the unsaved draft goes to the stateless simulation (state/preview.ts),
// so the path is recoloured during the drag; the drop is saved once, as one command.
import type Map from "ol/Map";
import Collection from "ol/Collection";
import type Feature from "ol/Feature";
import { click } from "ol/events/condition";
import type Circle from "ol/geom/Circle";
import type LineString from "ol/geom/LineString";
import type Point from "ol/geom/Point";
import Draw from "ol/interaction/Draw";
import Modify from "ol/interaction/Modify";
import Select from "ol/interaction/Select";
import Translate from "ol/interaction/Translate";
import Style from "ol/style/Style";
import type { Hazard, HazardIn } from "../../api/client";
import { editHazard, editWaypoints, hazardIn } from "../../state/commands";
import type { PlanContext } from "../../state/context";
import { moveTo } from "../../state/geometry";
import { Previewer } from "../../state/preview";
import type { Mode } from "../../state/store";
import type { OverheadLayers } from "./layers";
import { insertHintStyle } from "./styles";

type XY = { x: number; y: number };

const sameList = (a: XY[], b: XY[]) => a.length === b.length && a.every((p, i) => p.x === b[i].x && p.y === b[i].y);
const lineXY = (f: Feature<LineString>) => f.getGeometry()!.getCoordinates().map(([x, y]) => ({ x, y }));

/** Add the interactions to ``map``; the returned function switches them with the store's mode. */
export function addEditing(map: Map, layers: OverheadLayers, ctx: PlanContext): {
  setMode: (mode: Mode) => void; dispose: () => void } {
  const { api, store, history } = ctx;
  const previewer = new Previewer(api, store);
  const view = () => store.get().view!;
  const draft = (waypoints: XY[], hazards: Hazard[]) => previewer.show({ waypoints, hazards: hazards.map(hazardIn) });

  // A click in Add hazard or Add waypoints mode; nothing is drawn: the store shows the result.
  const draw = new Draw({ type: "Point", style: new Style({}), stopClick: true });
  draw.on("drawend", (e) => {
    const [x, y] = (e.feature.getGeometry() as Point).getCoordinates();
    if (view().mode === "hazard") store.view({ editing: { hazard: null, x, y } });
    else void history.run(editWaypoints(ctx, (list) => [...list, { x, y }]));
  });

  const select = new Select({ layers: [layers.hazardLayer, layers.suggestionLayer], condition: click, style: null, hitTolerance: 4 });
  select.on("select", (e) => {
    const f = e.selected[0];
    select.getFeatures().clear();
    const hazard = f?.get("hazard") as Hazard | undefined, suggestion = f?.get("suggestion");
    if (hazard) store.view({ editing: { hazard, x: hazard.x, y: hazard.y } });
    else if (suggestion) store.view({ editing: { hazard: null, x: suggestion.x, y: suggestion.y, suggestion } });
  });

  const rims = new Modify({ source: layers.hazards, pixelTolerance: 8, style: insertHintStyle, deleteCondition: () => false });
  let rimBefore: { id: number; before: HazardIn } | null = null;
  const rimNow = (f: Feature<Circle>) => {
    const g = f.getGeometry()!;
    const [x, y] = g.getCenter();
    return { x, y, radius: Math.max(0.05, g.getRadius()) };
  };
  rims.on("modifystart", (e) => {
    const f = e.features.item(0) as Feature<Circle>;
    const h = f.get("hazard") as Hazard;
    rimBefore = { id: h.id, before: hazardIn(h) };
    const follow = () => {
      if (!rimBefore) return;
      const hazards = view().hazards.map((k) => (k.id === h.id ? { ...k, ...rimNow(f) } : k));
      store.view({ hazards });
      draft(view().waypoints, hazards);
    };
    f.getGeometry()!.on("change", follow);
    rims.once("modifyend", () => f.getGeometry()!.un("change", follow));
  });
  rims.on("modifyend", (e) => {
    previewer.stop();
    const moved = rimBefore;
    rimBefore = null;
    if (!moved) return;
    const next = { ...moved.before, ...rimNow(e.features.item(0) as Feature<Circle>) };
    const b = moved.before;
    if (next.x === b.x && next.y === b.y && next.radius === b.radius) return;
    void history.run(editHazard(ctx, moved.id, next, b));
  });

  const insert = new Modify({ features: new Collection([layers.route]), pixelTolerance: 8, style: insertHintStyle });
  let routeBefore: XY[] | null = null;
  const followRoute = () => {
    if (!routeBefore) return;
    const waypoints = lineXY(layers.route);
    store.view({ waypoints });
    draft(waypoints, view().hazards);
  };
  layers.route.getGeometry()!.on("change", followRoute);
  insert.on("modifystart", () => { routeBefore = view().waypoints; });
  insert.on("modifyend", () => {
    previewer.stop();
    const before = routeBefore, final = lineXY(layers.route);
    routeBefore = null;
    if (before && !sameList(before, final)) void history.run(editWaypoints(ctx, () => final, before));
  });

  const translate = new Translate({ layers: [layers.waypointLayer], hitTolerance: 4 });
  let dragged: { index: number; before: XY[] } | null = null;
  const dropAt = (f: Feature) => { const [x, y] = (f.getGeometry() as Point).getCoordinates(); return { x, y }; };
  translate.on("translatestart", (e) => { dragged = { index: e.features.item(0).get("index"), before: view().waypoints }; });
  translate.on("translating", (e) => {
    if (!dragged) return;
    const waypoints = moveTo(dragged.before, dragged.index, dropAt(e.features.item(0)));
    store.view({ waypoints });
    draft(waypoints, view().hazards);
  });
  translate.on("translateend", (e) => {
    previewer.stop();
    const d = dragged;
    dragged = null;
    if (!d) return;
    const final = moveTo(d.before, d.index, dropAt(e.features.item(0)));
    if (!sameList(final, d.before)) void history.run(editWaypoints(ctx, () => final, d.before));
  });

  // Added in this order, handled in the reverse one: a press on a waypoint is a drag of it before
  // it can be an insertion, a rim drag or a new point, and a click that did nothing else selects.
  const all = [draw, select, rims, insert, translate];
  for (const i of all) map.addInteraction(i);
  const activeIn: [Draw | Select | Modify | Translate, Mode[]][] = [
    [draw, ["hazard", "waypoint"]], [select, ["pan"]], [rims, ["pan"]], [insert, ["waypoint"]], [translate, ["pan", "waypoint"]]];
  return {
    setMode: (mode) => { for (const [i, modes] of activeIn) i.setActive(modes.includes(mode)); },
    dispose: () => { previewer.stop(); layers.route.getGeometry()!.un("change", followRoute); for (const i of all) map.removeInteraction(i); },
  };
}
