// One state store for the app; views subscribe and re-render from it, never from each other.
import type { Hazard, HazardIn, Heights, Plan, Proposal, RoverGeometry, Simulation, Suggestion, TerrainOut, TileMatrixSet } from "../api/client";

import type { DriveSlice } from "./drives";
import type { Point } from "./geometry";

export type Mode = "pan" | "hazard" | "waypoint";

export interface PlanView {
  plan: Plan;
  terrain: TerrainOut;
  // The terrain's TileMatrixSet, fetched with the plan (null: the terrain has no tiles, or it failed).
  tms: TileMatrixSet | null;
  hazards: Hazard[];
  waypoints: Point[];
  waypointsVersion: number; // the revision that last changed the waypoints shown (what a change to them is based on)
  simulation: Simulation | null;
  heights: Heights | null;
  revision: number; // the newest revision seen (of an answer, an event or the simulation)
  mode: Mode;
  // The open hazard window: an existing hazard, a new one at (x, y), or a suggestion being accepted.
  // ``draft``: the user's own values to show instead of the hazard's (their edit, to make again on a colleague's).
  editing: { hazard: Hazard | null; x: number; y: number; suggestion?: Suggestion; draft?: HazardIn } | null;
  rover: RoverGeometry | null; // the plan's rover geometry, once loaded
  suggestions: Suggestion[]; // hazards the terrain suggests, shown dashed until accepted or rejected
  proposal: Proposal | null; // a repaired route, shown as a ghost path until accepted or discarded
  problem: string; // why the last edit was not saved ("" once an edit is saved again)
  readOnly: boolean; // a past revision: shown, never edited
  drives?: DriveSlice; // the plan's executed drives and the one selected (state/drives.ts), once loaded
}

export interface AppState {
  session: { username: string; role: string } | null;
  route: { name: "plans" } | { name: "account" } | { name: "admin" } | { name: "plan"; id: number }
    | { name: "revision"; id: number; revision: number };
  view: PlanView | null;
}

type Listener = (state: AppState) => void;

export class Store {
  private state: AppState = { session: null, route: { name: "plans" }, view: null };
  private listeners = new Set<Listener>();

  get(): AppState {
    return this.state;
  }

  set(patch: Partial<AppState>): void {
    this.state = { ...this.state, ...patch };
    for (const listener of this.listeners) listener(this.state);
  }

  /** Update the open plan's view (no-op when none is open). */
  view(patch: Partial<PlanView>): void {
    if (this.state.view) this.set({ view: { ...this.state.view, ...patch } });
  }

  subscribe(listener: Listener): () => void {
    this.listeners.add(listener);
    return () => this.listeners.delete(listener);
  }
}
