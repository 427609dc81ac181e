// What the overhead view frames when a plan opens (pure, Vitest): the plan's route, its waypoints and
// its hazards' discs, with a margin, so that a drive of a few hundred metres on a 16 km terrain opens
// at a scale where its waypoints and hazards can be read and worked on; the whole terrain when the
// plan has neither, or when the route already spans a good part of the terrain. The user zooms out
// from there as far as the whole terrain.
import type { Point } from "../../state/geometry";
import type { Extent } from "./map";

export const MARGIN = 0.12; // of the route box's side, each side
export const MIN_SIDE = 40; // metres: one waypoint or a short route is framed with its surroundings
export const WHOLE = 0.25; // a route frame of this fraction of the terrain's side or more: the whole terrain

/**
 * The box to fit on open: the waypoints and the hazard discs grown by MARGIN a side and to at least
 * MIN_SIDE (about its centre); the terrain's ``bounds`` when there is nothing to frame, or when that
 * box is WHOLE of the terrain's side or more.
 *
 * >>> routeFrame([{ x: 0, y: 0 }, { x: 100, y: 0 }], [], [-5000, -5000, 5000, 5000])
 * [-12, -20, 112, 20]
 */
export function routeFrame(waypoints: Point[], hazards: { x: number; y: number; radius: number }[], bounds: Extent): Extent {
  const xs: number[] = [], ys: number[] = [];
  for (const w of waypoints) { xs.push(w.x); ys.push(w.y); }
  for (const h of hazards) { xs.push(h.x - h.radius, h.x + h.radius); ys.push(h.y - h.radius, h.y + h.radius); }
  if (!xs.length) return bounds;
  const x0 = Math.min(...xs), x1 = Math.max(...xs), y0 = Math.min(...ys), y1 = Math.max(...ys);
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  const w = Math.max(MIN_SIDE, (x1 - x0) * (1 + 2 * MARGIN)), h = Math.max(MIN_SIDE, (y1 - y0) * (1 + 2 * MARGIN));
  // A route over a good part of its terrain reads at the terrain's own scale, and the terrain around
  // it is worth seeing (the 100 m demo terrain): only a route that would be a speck is zoomed to.
  if (Math.max(w, h) >= WHOLE * Math.max(bounds[2] - bounds[0], bounds[3] - bounds[1])) return bounds;
  return [cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2];
}
