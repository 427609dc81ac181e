// The editing gestures (gestures.ts) fed by OpenLayers interactions, each ending in one command of
// state/commands.ts:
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
import type Interaction from "ol/interaction/Interaction";
import Draw from "ol/interaction/Draw";
import Modify from "ol/interaction/Modify";
import Select from "ol/interaction/Select";
import Translate from "ol/interaction/Translate";
import Style from "ol/style/Style";
import type { Hazard } from "../../api/client";
import { editHazard, editWaypoints, hazardIn } from "../../state/commands";
import type { PlanContext } from "../../state/context";
import { Previewer } from "../../state/preview";
import type { Mode } from "../../state/store";
import { clickAction, type GestureName, isActive, RimDrag, RouteEdit, WaypointDrag, windowFor } from "./gestures";
import type { OverheadLayers } from "./layers";
import { insertHintStyle } from "./styles";

type XY = { x: number; y: number };
const lineXY = (f: Feature<LineString>) => f.getGeometry()!.getCoordinates().map(([x, y]) => ({ x, y }));
const pointXY = (f: Feature) => { const [x, y] = (f.getGeometry() as Point).getCoordinates(); return { x, y }; };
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
  const view = () => store.get().view!;
  const draft = (waypoints: XY[], hazards: Hazard[]) => previewer.show({ waypoints, hazards: hazards.map(hazardIn) });
  // Colleagues see a drag of the route as this user's draft path (state/presence.ts).
  const reportDraft = (waypoints: XY[]) =>
    ctx.presence.report({ dragging: { kind: "waypoint", id: 0, waypoints: waypoints.map((w) => [w.x, w.y]) } });
  // The waypoints' version when a drag began: the drag is based on the list it started from.
  let dragVersion = 0;
  const saveWaypoints = (edit: { before: XY[]; after: XY[] } | null) => {
    if (edit) void history.run(editWaypoints(ctx, () => edit.after, edit.before, dragVersion));
  };

  // What a click at (x, y) does in Add hazard or Add waypoints mode: open the Hazard window there, or
  // append a waypoint.
  const actAt = (x: number, y: number) => {
    const action = clickAction(view().mode, { x, y });
    if ("openHazardAt" in action) store.view({ editing: { hazard: null, ...action.openHazardAt } });
    else void history.run(editWaypoints(ctx, (list) => [...list, action.append]));
  };
  // A click in those modes; nothing is drawn: the store shows the result.
  const draw = new Draw({ type: "Point", style: new Style({}), stopClick: true });
  draw.on("drawend", (e) => {
    const [x, y] = (e.feature.getGeometry() as Point).getCoordinates();
    actAt(x, y);
  });

  // The keyboard's click: Enter (or Space) on the focused map in Add hazard or Add waypoints mode acts at
  // the map's centre, which the arrow keys move (OpenLayers' keyboard pan); the Hazard window then
  // takes typed coordinates as well.
  const target = map.getTargetElement()!;
  const onKey = (e: KeyboardEvent) => {
    if ((e.key !== "Enter" && e.key !== " ") || view().mode === "pan" || view().editing) return;
    const centre = map.getView().getCenter();
    if (!centre) return;
    e.preventDefault();
    actAt(centre[0], centre[1]);
  };
  target.addEventListener("keydown", onKey);

  const select = new Select({ layers: [layers.hazardLayer, layers.suggestionLayer], condition: click, style: null, hitTolerance: 4 });
  select.on("select", (e) => {
    const f = e.selected[0];
    select.getFeatures().clear();
    const editing = windowFor(f?.get("hazard"), f?.get("suggestion"));
    if (editing) store.view({ editing });
  });

  const rims = new Modify({ source: layers.hazards, pixelTolerance: 8, style: insertHintStyle, deleteCondition: () => false });
  const rim = new RimDrag();
  rims.on("modifystart", (e) => {
    const f = e.features.item(0) as Feature<Circle>;
    rim.start(f.get("hazard") as Hazard);
    const dragged = f.get("hazard") as Hazard;
    const follow = () => {
      const hazards = rim.move(view().hazards, circleOf(f));
      if (!hazards) return;
      ctx.presence.report({ dragging: { kind: "hazard", id: dragged.id, waypoints: null } });
      store.view({ hazards });
      draft(view().waypoints, hazards);
    };
    f.getGeometry()!.on("change", follow);
    rims.once("modifyend", () => f.getGeometry()!.un("change", follow));
  });
  rims.on("modifyend", (e) => {
    previewer.stop();
    ctx.presence.report({ dragging: null });
    const edit = rim.end(circleOf(e.features.item(0) as Feature<Circle>));
    if (edit) void history.run(editHazard(ctx, edit.id, edit.after, edit.before, edit.version));
  });

  const insert = new Modify({ features: new Collection([layers.route]), pixelTolerance: 8, style: insertHintStyle });
  const route = new RouteEdit();
  const followRoute = () => {
    const waypoints = route.move(lineXY(layers.route));
    if (!waypoints) return;
    reportDraft(waypoints);
    store.view({ waypoints });
    draft(waypoints, view().hazards);
  };
  layers.route.getGeometry()!.on("change", followRoute);
  insert.on("modifystart", () => { dragVersion = view().waypointsVersion; route.start(view().waypoints); });
  insert.on("modifyend", () => {
    previewer.stop();
    ctx.presence.report({ dragging: null });
    saveWaypoints(route.end(lineXY(layers.route)));
  });

  const translate = new Translate({ layers: [layers.waypointLayer], hitTolerance: 4 });
  const waypoint = new WaypointDrag();
  translate.on("translatestart", (e) => {
    dragVersion = view().waypointsVersion;
    waypoint.start(view().waypoints, e.features.item(0).get("index"));
  });
  translate.on("translating", (e) => {
    const waypoints = waypoint.move(pointXY(e.features.item(0)));
    if (!waypoints) return;
    reportDraft(waypoints);
    store.view({ waypoints });
    draft(waypoints, view().hazards);
  });
  translate.on("translateend", (e) => {
    previewer.stop();
    ctx.presence.report({ dragging: null });
    saveWaypoints(waypoint.end(pointXY(e.features.item(0))));
  });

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
