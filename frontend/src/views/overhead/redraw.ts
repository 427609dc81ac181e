// What the overhead view must redraw when the store changes, from the identities of what it drew
// last (the store replaces what changed and keeps the rest, so identity is the change). Pure, so
// that "a waypoint edit does not rebuild the hazards" is tested alone (tests/overheadRedraw.test.ts).
import type { PlanView } from "../../state/store";

/** What was drawn last: the store's values, compared by identity only. */
export type Drawn = Pick<PlanView, "hazards" | "suggestions" | "proposal" | "simulation" | "waypoints">;

export interface Redraw {
  hazards: boolean;
  suggestions: boolean;
  proposal: boolean; // the repair's ghost path
  path: boolean; // the coloured spans (or the plain polyline before a simulation)
  waypoints: boolean; // the dots, their numbers and turn rings, and the polyline edits go into
  recolour: boolean; // a new simulation: the edit's "recoloured" measure closes when it is drawn
}

/** The layers to redraw going from ``drawn`` (null: nothing yet) to ``view``. */
export function redrawFor(drawn: Drawn | null, view: Drawn): Redraw {
  const changed = <K extends keyof Drawn>(key: K) => !drawn || drawn[key] !== view[key];
  const path = changed("simulation") || changed("waypoints"); // the turn rings come with the simulation
  return { hazards: changed("hazards"), suggestions: changed("suggestions"), proposal: changed("proposal"), path,
    waypoints: path, recolour: changed("simulation") };
}

export const drawnOf = ({ hazards, suggestions, proposal, simulation, waypoints }: Drawn): Drawn =>
  ({ hazards, suggestions, proposal, simulation, waypoints });

/** The view has drawn with its data once the path is simulated, or there is nothing to simulate. */
export const hasItsData = (view: Pick<PlanView, "simulation" | "waypoints">): boolean =>
  view.simulation !== null || view.waypoints.length < 2;
