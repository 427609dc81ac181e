// The Hazard window's rules apart from its DOM (tests/hazardForm.test.ts): what it shows when it
// opens, how the typed values are read (and why one is refused), what it does when a save fails,
// and when the terrain's height is pre-filled for a new hazard. panels/hazardDialog.ts wires them.
import { ApiError, errorMessage, type Heights, type HazardIn } from "../api/client";
import { EditAgain, KeptTheirs } from "./conflicts";
import { heightAt, heightAtPoint } from "./heights";
import type { PlanView } from "./store";

export type Editing = NonNullable<PlanView["editing"]>;
export const HAZARD_FIELDS = ["x", "y", "z", "radius", "comment"] as const;
export type HazardField = (typeof HAZARD_FIELDS)[number];
export type HazardTexts = Record<HazardField, string>;
export type HazardErrors = Partial<Record<HazardField, string>>;

const fixed = (v: number | null | undefined) => (v === null || v === undefined ? "" : v.toFixed(2));

/**
 * What the window shows for ``editing``: the user's own draft (an edit to make again on a
 * colleague's hazard) before the hazard, a suggestion's values, or a new hazard's defaults; Delete
 * only for a stored hazard; ``lookUpHeight`` when the height is the terrain's, still to be found.
 */
export function shownFor(editing: Editing): { texts: HazardTexts; deletable: boolean; lookUpHeight: boolean } {
  const h = editing.draft ?? editing.hazard;
  const s = editing.suggestion;
  return {
    texts: {
      x: editing.x.toFixed(2), y: editing.y.toFixed(2), z: fixed(h ? h.z : s ? s.z : null),
      radius: h ? String(h.radius) : s ? s.radius.toFixed(2) : "1.0", comment: h ? h.comment : s ? s.comment : "",
    },
    deletable: !!h,
    lookUpHeight: !h && (!s || s.z === null),
  };
}

/** The number a field holds, or NaN when it holds none (empty, or not a number). */
const numberIn = (text: string) => (text.trim() === "" ? NaN : Number(text.trim()));

/**
 * The hazard the texts describe, or why not, field by field. X, Y and Radius are numbers (a radius
 * above 0); an empty Height is the terrain's. A suggestion keeps its provenance when accepted,
 * edited or not, and so does an edited auto hazard.
 */
export function readHazard(texts: HazardTexts, editing: Editing | null): { value: HazardIn } | { errors: HazardErrors } {
  const errors: HazardErrors = {};
  const [x, y, radius] = [numberIn(texts.x), numberIn(texts.y), numberIn(texts.radius)];
  for (const [key, v] of [["x", x], ["y", y], ["radius", radius]] as const) {
    if (!Number.isFinite(v)) errors[key] = "a number is needed";
  }
  if (Object.keys(errors).length === 0 && radius <= 0) errors.radius = "must be greater than 0";
  const z = texts.z.trim() === "" ? null : Number(texts.z);
  if (z !== null && !Number.isFinite(z)) errors.z = "a number, or empty for the terrain height";
  if (Object.keys(errors).length > 0) return { errors };
  const source = editing?.suggestion || editing?.hazard?.source === "auto" ? "auto" : "manual";
  return { value: { x, y, z, radius, comment: texts.comment, source } };
}

/**
 * What the window does when its save did not go through: ``stay`` open (the user chose to edit
 * their change again, and it is shown on the colleague's hazard), ``close`` (the user kept the
 * colleague's), or say why next to the field the refusal is about (else next to the comment).
 */
export function afterFailedSave(e: unknown): "stay" | "close" | { field: HazardField; message: string } {
  if (e instanceof EditAgain) return "stay";
  if (e instanceof KeptTheirs) return "close";
  const field = e instanceof ApiError && e.field && (HAZARD_FIELDS as readonly string[]).includes(e.field)
    ? (e.field as HazardField) : "comment";
  return { field, message: errorMessage(e) };
}

/**
 * A new hazard's height, pre-filled from the terrain at the clicked centre at the DEM's full
 * resolution (the point query: a decimated grid would give a hillside's average, not the top of a
 * rock). Without a point query the decimated heights answer, and if they arrive only after the
 * window opened, the height is filled in then, as it would have been. Never over what the user typed.
 */
export class HeightPrefill {
  private shown: Editing | null = null;
  private typed = false;
  private fromGrid = false;

  /** The window shows ``editing`` now (null: closed); false when it already showed it. */
  show(editing: Editing | null): boolean {
    if (editing === this.shown) return false;
    this.shown = editing;
    this.typed = false;
    return true;
  }

  /** The user typed in the Height field. */
  type(): void {
    this.typed = true;
  }

  /** Whether a height found for ``editing`` may go into the field: its window is still open, and empty. */
  mayFill(editing: Editing, zText: string): boolean {
    return this.shown === editing && !this.typed && zText === "";
  }

  /** The terrain's height at ``editing``'s centre: ``query``'s, else (no point query) ``heights()``'s. */
  lookUp(editing: Editing, query: (x: number, y: number) => Promise<number | null>,
    heights: () => Heights | null): Promise<number | null> {
    this.fromGrid = false;
    return heightAtPoint(query, (x, y) => { this.fromGrid = true; return heightAt(heights(), x, y); }, editing.x, editing.y);
  }

  /** The heights are ``heights`` now: the height to fill in for the new hazard shown, or null. */
  fromHeights(editing: Editing | null, heights: Heights | null, zText: string): number | null {
    if (!editing || editing.hazard || editing.suggestion || !this.fromGrid || !this.mayFill(editing, zText)) return null;
    return heightAt(heights, editing.x, editing.y);
  }
}
