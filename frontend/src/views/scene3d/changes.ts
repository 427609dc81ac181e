// The 3D view's syncing rules, apart from three.js so that they are tested alone
// (tests/sceneChanges.test.ts): what must be rebuilt when the store changes, when what is draped
// may be draped again, which ground it is draped on, and when the view counts as ready. A
// software renderer pays for every rebuilt mesh and every frame, so only what changed is redone.
import type { Heights, Simulation } from "../../api/client";
import type { PlanView } from "../../state/store";

/** What the overlays were last built from: the store's values, compared by identity. */
export interface Built { simulation: Simulation | null; hazards: PlanView["hazards"] }

/**
 * The overlays to rebuild going from ``built`` (null: none yet) to ``view``; ``redrape`` when the
 * ground under them changed (finer heights arrived), which moves both.
 */
export function rebuildFor(built: Built | null, view: Built, redrape: boolean): { path: boolean; hazards: boolean } {
  return {
    path: redrape || !built || built.simulation !== view.simulation,
    hazards: redrape || !built || built.hazards !== view.hazards,
  };
}

/** Finer plan heights arrived with this store change (the terrain patch and the drapes follow them). */
export const heightsArrived = (before: Heights | null, after: Heights | null): boolean =>
  after !== null && after !== before;

/**
 * The height things are draped on at a point: ``coarse`` from the pyramid's coarsest level,
 * ``fine`` from the finest loaded (chunk tiles, else the plan's heights). With chunks the finest
 * surface is what is drawn near the path; with the two meshes the higher of both, so that what is
 * draped stays on top of either.
 */
export function drapeHeight(chunked: boolean, coarse: number | null, fine: number | null): number | null {
  if (chunked) return fine ?? coarse;
  return coarse === null ? fine : fine === null ? coarse : Math.max(coarse, fine);
}

/**
 * Re-drape as full-resolution height tiles arrive, at most once per ``intervalMs``: the draping
 * walks every sample, and the tiles come in bursts.
 */
export class DrapeThrottle {
  private drapedOn = 0;
  private drapedAt = -Infinity;
  private waiting = false;

  constructor(private intervalMs = 1000) {}

  /**
   * ``finest`` counts the full-resolution tiles loaded. "now": drape now; a number: come back in
   * that many milliseconds (once; then call ``woke``); null: nothing to do.
   */
  decide(finest: number, now: number): "now" | number | null {
    if (finest === this.drapedOn) return null;
    const wait = this.drapedAt + this.intervalMs - now;
    if (wait > 0) {
      if (this.waiting) return null;
      this.waiting = true;
      return wait;
    }
    this.drapedOn = finest;
    this.drapedAt = now;
    return "now";
  }

  woke(): void {
    this.waiting = false;
  }
}

/**
 * The first frame that shows the plan: the terrain drawn (every chunk wanted, or the image
 * loaded) with its heights, and the rover on the path if there is one.
 */
export const isReady = (s: { heights: boolean; terrainDrawn: boolean; hasPath: boolean; roverShown: boolean }): boolean =>
  s.heights && s.terrainDrawn && (!s.hasPath || s.roverShown);

/** A press and release this close (pixels, Manhattan) is a click; farther, it was an orbit. */
export function isClick(pressed: [number, number] | null, released: [number, number]): boolean {
  return pressed !== null && Math.abs(released[0] - pressed[0]) + Math.abs(released[1] - pressed[1]) < 4;
}

/** Where the follow camera starts: behind the rover along its heading and above it, by its size. */
export function behindRover(p: { x: number; y: number; z: number }, heading: number, span: number): [number, number, number] {
  const back = span * 2.2;
  return [p.x - Math.cos(heading) * back, p.y - Math.sin(heading) * back, p.z + back * 0.6];
}

/**
 * Frames on demand: however often a frame is asked for before the next display refresh, one is
 * drawn; none once stopped (the view was disposed).
 */
export class FrameRequests {
  private queued = false;
  private stopped = false;

  constructor(private draw: () => void,
    private schedule: (callback: () => void) => void = (callback) => requestAnimationFrame(() => callback())) {}

  request(): void {
    if (this.queued || this.stopped) return;
    this.queued = true;
    this.schedule(() => {
      this.queued = false;
      if (!this.stopped) this.draw();
    });
  }

  stop(): void {
    this.stopped = true;
  }
}
