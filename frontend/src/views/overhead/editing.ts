// What the overhead view's editing does, apart from OpenLayers (tests/editing.test.ts): each
// gesture of gestures.ts between the store and its outputs. While something is dragged the store
// shows the draft, the draft goes to the preview simulation and colleagues see it (presence); the
// drop ends the preview and saves once, as one command; a click opens the Hazard window or appends.
// interactions.ts feeds it OpenLayers' events and gives it the outputs.
import type { Hazard, Suggestion } from "../../api/client";
import { hazardIn } from "../../state/commands";
import type { Point } from "../../state/geometry";
import type { Own } from "../../state/presence";
import type { Draft } from "../../state/preview";
import type { PlanView, Store } from "../../state/store";
import { type Circle, clickAction, type HazardEdit, RimDrag, RouteEdit, WaypointDrag, type WaypointEdit, windowFor } from "./gestures";

/** Where the editing's effects go besides the store: the preview, presence, and the commands. */
export interface EditingOutputs {
  preview(draft: Draft): void;
  stopPreview(): void;
  report(change: Partial<Own>): void;
  /** Save a drag of the waypoints, based on ``version``, the list's when the drag began. */
  saveWaypoints(edit: WaypointEdit, version: number): void;
  append(at: Point): void;
  saveHazard(edit: HazardEdit): void;
}

export class EditSession {
  private readonly rim = new RimDrag();
  private readonly route = new RouteEdit();
  private readonly waypoint = new WaypointDrag();
  private dragVersion = 0; // the waypoints' version when a drag began: the drag is based on the list it started from

  constructor(private readonly store: Store, private readonly out: EditingOutputs) {}

  private get view(): PlanView {
    return this.store.get().view!;
  }

  /** A click (or the keyboard's Enter) at ``at`` in Add hazard or Add waypoints mode. */
  clickAt(at: Point): void {
    const action = clickAction(this.view.mode, at);
    if ("openHazardAt" in action) this.store.view({ editing: { hazard: null, ...action.openHazardAt } });
    else this.out.append(action.append);
  }

  /**
   * A key on the focused map, whose centre is ``centre``: Enter or Space acts there in those modes
   * (the arrow keys move the centre). True when it did, so the key does nothing else.
   */
  key(key: string, centre: Point | null): boolean {
    if ((key !== "Enter" && key !== " ") || this.view.mode === "pan" || this.view.editing || !centre) return false;
    this.clickAt(centre);
    return true;
  }

  /** A click selected ``hazard`` or ``suggestion`` (or nothing): its window opens. */
  select(hazard: Hazard | undefined, suggestion: Suggestion | undefined): void {
    const editing = windowFor(hazard, suggestion);
    if (editing) this.store.view({ editing });
  }

  rimStart(hazard: Hazard): void {
    this.rim.start(hazard);
  }

  /** The rim or centre of ``id`` dragged to ``circle``. */
  rimMove(id: number, circle: Circle): void {
    const hazards = this.rim.move(this.view.hazards, circle);
    if (!hazards) return;
    this.out.report({ dragging: { kind: "hazard", id, waypoints: null } });
    this.store.view({ hazards });
    this.draft(this.view.waypoints, hazards);
  }

  rimEnd(circle: Circle): void {
    this.dragEnded();
    const edit = this.rim.end(circle);
    if (edit) this.out.saveHazard(edit);
  }

  /** A press on the waypoint polyline (an insertion, or an Alt+click deletion). */
  routeStart(): void {
    this.dragVersion = this.view.waypointsVersion;
    this.route.start(this.view.waypoints);
  }

  /** The polyline is ``line`` now (by the user's hand only between start and end). */
  routeMove(line: Point[]): void {
    this.waypointsMoved(this.route.move(line));
  }

  routeEnd(line: Point[]): void {
    this.dragEnded();
    this.saveWaypoints(this.route.end(line));
  }

  waypointStart(index: number): void {
    this.dragVersion = this.view.waypointsVersion;
    this.waypoint.start(this.view.waypoints, index);
  }

  waypointMove(at: Point): void {
    this.waypointsMoved(this.waypoint.move(at));
  }

  waypointEnd(at: Point): void {
    this.dragEnded();
    this.saveWaypoints(this.waypoint.end(at));
  }

  private waypointsMoved(waypoints: Point[] | null): void {
    if (!waypoints) return;
    // Colleagues see a drag of the route as this user's draft path (state/presence.ts).
    this.out.report({ dragging: { kind: "waypoint", id: 0, waypoints: waypoints.map((w) => [w.x, w.y]) } });
    this.store.view({ waypoints });
    this.draft(waypoints, this.view.hazards);
  }

  private saveWaypoints(edit: WaypointEdit | null): void {
    if (edit) this.out.saveWaypoints(edit, this.dragVersion);
  }

  private draft(waypoints: Point[], hazards: Hazard[]): void {
    this.out.preview({ waypoints, hazards: hazards.map(hazardIn) });
  }

  private dragEnded(): void {
    this.out.stopPreview();
    this.out.report({ dragging: null });
  }
}
