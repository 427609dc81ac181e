// Plane geometry for editing the path on the map (pure: tested alone).
/** A point of the plan's planar frame (m): a waypoint, a click, a hazard's centre. The one such type. */
export type Point = { x: number; y: number };

export interface SegmentHit { index: number; point: Point; distance: number }

/** The segment of the polyline nearest to ``p``: its first waypoint's index, the foot point, distance. */
export function nearestSegment(points: Point[], p: Point): SegmentHit | null {
  let best: SegmentHit | null = null;
  for (let i = 0; i + 1 < points.length; i++) {
    const a = points[i], b = points[i + 1];
    const dx = b.x - a.x, dy = b.y - a.y;
    const len2 = dx * dx + dy * dy;
    const t = len2 === 0 ? 0 : Math.max(0, Math.min(1, ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2));
    const foot = { x: a.x + t * dx, y: a.y + t * dy };
    const distance = Math.hypot(p.x - foot.x, p.y - foot.y);
    if (!best || distance < best.distance) best = { index: i, point: foot, distance };
  }
  return best;
}

/** Index of the first point within ``radius`` of ``p`` (the last drawn wins: it lies on top), or -1. */
export function pointNear(points: Point[], p: Point, radius: number): number {
  for (let i = points.length - 1; i >= 0; i--) if (Math.hypot(points[i].x - p.x, points[i].y - p.y) <= radius) return i;
  return -1;
}

/** ``points`` with ``p`` inserted after index ``after``. */
export function insertAfter(points: Point[], after: number, p: Point): Point[] {
  return [...points.slice(0, after + 1), p, ...points.slice(after + 1)];
}

/** ``points`` with the one at ``index`` moved to ``p``. */
export function moveTo(points: Point[], index: number, p: Point): Point[] {
  return points.map((q, k) => (k === index ? p : q));
}
