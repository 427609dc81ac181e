// Recolouring the path while something is being dragged: the unsaved waypoints and hazards go to the
// stateless simulation; at most one request is in flight, and only the latest pending one is sent.
import type { Api, HazardIn, Simulation } from "../api/client";
import type { Point } from "./geometry";
import { markEdit } from "./perf";
import type { Store } from "./store";

export interface Draft { waypoints: Point[]; hazards: HazardIn[] }

export class Previewer {
  private pending: Draft | null = null;
  private busy = false;
  private generation = 0;

  constructor(private api: Api, private store: Store) {}

  /** Show ``draft`` now (waypoints, hazards) and its simulation as soon as it is computed. */
  show(draft: Draft): void {
    markEdit();
    this.pending = draft;
    if (!this.busy) void this.next();
  }

  /** The drag ended: answers still on their way are dropped (the saved plan's simulation follows). */
  stop(): void {
    this.generation++;
    this.pending = null;
  }

  private async next(): Promise<void> {
    const draft = this.pending;
    const view = this.store.get().view;
    this.pending = null;
    if (!draft || !view) return;
    const generation = this.generation;
    this.busy = true;
    try {
      if (draft.waypoints.length < 2) return;
      const s = view.plan.settings;
      const result = await this.api.simulate({
        terrain_id: view.terrain.id, rover: view.plan.rover, waypoints: draft.waypoints, hazards: draft.hazards, step: s.step,
        // The seed's small-angle solver while dragging: 2-8x faster, and the plan's own simulation
        // (exact by default) replaces it when the drag ends. The Pose readout says which one it shows.
        safe_distance: s.safe_distance, collision_distance: s.collision_distance, mode: "small_angle",
      });
      const now = this.store.get().view;
      if (generation !== this.generation || !now) return;
      const simulation: Simulation = { ...result, revision: now.revision };
      this.store.view({ simulation }); // the overhead view draws it at once and closes the measure
    } catch {
      // A draft that cannot be simulated (e.g. a waypoint dragged off the terrain) keeps the last colours.
    } finally {
      this.busy = false;
      if (this.pending) void this.next();
    }
  }
}
