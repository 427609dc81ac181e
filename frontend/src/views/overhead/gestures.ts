// The overhead view's editing gestures as small state machines, apart from OpenLayers so that they
// are tested alone (tests/gestures.test.ts): each drag starts from what the store showed, says
// what to show while it moves (the unsaved draft), and at the drop what one command to save, or
// nothing when nothing moved. interactions.ts feeds them OpenLayers' events.
import type { Hazard, HazardIn, Suggestion } from "../../api/client";
import { hazardIn } from "../../state/commands";
import { moveTo, type Point } from "../../state/geometry";
import type { Mode, PlanView } from "../../state/store";

export interface WaypointEdit { before: Point[]; after: Point[] }
/** ``version``: the hazard's when the drag began (a colleague's change since is a conflict, not overwritten). */
export interface HazardEdit { id: number; before: HazardIn; after: HazardIn; version: number }
export interface Circle { x: number; y: number; radius: number }

/** The gestures, and the modes each is active in. */
export type GestureName = "click" | "select" | "rims" | "insert" | "translate";
const ACTIVE_IN: Record<GestureName, Mode[]> = {
  click: ["hazard", "waypoint"], // a new hazard's window, or a waypoint appended
  select: ["pan"], // open a hazard's or a suggestion's window
  rims: ["pan"], // drag a hazard's rim (radius) or centre (position)
  insert: ["waypoint"], // a click on a segment inserts a waypoint; Alt+click deletes one
  translate: ["pan", "waypoint"], // drag a waypoint
};

export const isActive = (gesture: GestureName, mode: Mode): boolean => ACTIVE_IN[gesture].includes(mode);

const sameList = (a: Point[], b: Point[]) => a.length === b.length && a.every((p, i) => p.x === b[i].x && p.y === b[i].y);

/** What a click does in ``mode``: open the window of a new hazard there, or append a waypoint. */
export function clickAction(mode: Mode, at: Point): { openHazardAt: Point } | { append: Point } {
  return mode === "hazard" ? { openHazardAt: at } : { append: at };
}

/** The hazard window for what a click selected (a hazard, a suggestion, or nothing). */
export function windowFor(hazard: Hazard | undefined, suggestion: Suggestion | undefined): PlanView["editing"] {
  if (hazard) return { hazard, x: hazard.x, y: hazard.y };
  if (suggestion) return { hazard: null, x: suggestion.x, y: suggestion.y, suggestion };
  return null;
}

/** Dragging one waypoint: the list before the drag and which one moves. */
export class WaypointDrag {
  private drag: { index: number; before: Point[] } | null = null;

  start(before: Point[], index: number): void {
    this.drag = { index, before };
  }

  /** The list to show while the waypoint is at ``at`` (null: no drag under way). */
  move(at: Point): Point[] | null {
    return this.drag ? moveTo(this.drag.before, this.drag.index, at) : null;
  }

  /** The drop at ``at``: the edit to save, or null when the waypoint is back where it was. */
  end(at: Point): WaypointEdit | null {
    const d = this.drag;
    this.drag = null;
    if (!d) return null;
    const after = moveTo(d.before, d.index, at);
    return sameList(after, d.before) ? null : { before: d.before, after };
  }
}

/**
 * Editing the waypoint polyline: a press on a segment inserts a vertex (which the button held down
 * drags on), Alt+click removes one. The polyline also changes when the store redraws it; only the
 * changes between start and end are the user's.
 */
export class RouteEdit {
  private before: Point[] | null = null;

  start(before: Point[]): void {
    this.before = before;
  }

  /** The list to show while the polyline is ``line`` (null: not the user's change). */
  move(line: Point[]): Point[] | null {
    return this.before ? line : null;
  }

  end(final: Point[]): WaypointEdit | null {
    const before = this.before;
    this.before = null;
    return before && !sameList(before, final) ? { before, after: final } : null;
  }
}

// A rim dragged through the centre leaves a small hazard, never a negative or zero radius.
const MIN_RADIUS = 0.05;

/** Dragging a hazard's rim (its radius) or its centre (its position). */
export class RimDrag {
  private drag: { id: number; before: HazardIn; version: number } | null = null;

  start(hazard: Hazard): void {
    this.drag = { id: hazard.id, before: hazardIn(hazard), version: hazard.version };
  }

  /** ``hazards`` with the dragged one shown as ``circle`` (null: no drag under way). */
  move(hazards: Hazard[], circle: Circle): Hazard[] | null {
    const d = this.drag;
    return d ? hazards.map((h) => (h.id === d.id ? { ...h, ...shape(circle) } : h)) : null;
  }

  /** The drop as ``circle``: the edit to save, or null when the hazard is unchanged. */
  end(circle: Circle): HazardEdit | null {
    const d = this.drag;
    this.drag = null;
    if (!d) return null;
    const after = { ...d.before, ...shape(circle) };
    const b = d.before;
    return after.x === b.x && after.y === b.y && after.radius === b.radius ? null
      : { id: d.id, before: b, after, version: d.version };
  }
}

const shape = (c: Circle): Circle => ({ x: c.x, y: c.y, radius: Math.max(MIN_RADIUS, c.radius) });
