import type { Heights } from "../api/client";

/**
 * The terrain height at world (x, y), bilinear between cell centres as the backend samples it
 * (docs/design.md §3), holding the edge value in the half cell between the outermost centres and the
 * bounds; null off the terrain or where a cell that contributes is nodata.
 */
export function heightAt(h: Heights | null, x: number, y: number): number | null {
  if (!h || !Number.isFinite(x) || !Number.isFinite(y)) return null;
  const fc = (x - h.origin[0]) / h.cell[0] - 0.5;
  const fr = (h.origin[1] - y) / h.cell[1] - 0.5;
  if (fc < -0.5 || fr < -0.5 || fc > h.cols - 0.5 || fr > h.rows - 0.5) return null;
  const c = Math.max(0, Math.min(h.cols - 2, Math.floor(fc)));
  const r = Math.max(0, Math.min(h.rows - 2, Math.floor(fr)));
  const tc = h.cols < 2 ? 0 : Math.max(0, Math.min(1, fc - c));
  const tr = h.rows < 2 ? 0 : Math.max(0, Math.min(1, fr - r));
  let z = 0;
  // Only corners with weight count: a nodata neighbour must not blank a point on a valid centre.
  for (const [dr, dc, w] of [[0, 0, (1 - tr) * (1 - tc)], [0, 1, (1 - tr) * tc], [1, 0, tr * (1 - tc)], [1, 1, tr * tc]]) {
    if (w === 0) continue;
    const v = h.z[(r + dr) * h.cols + c + dc];
    if (Number.isNaN(v)) return null;
    z += w * v;
  }
  return z;
}

type Query = (x: number, y: number) => Promise<number | null>;

// A 404 or 405 means the server has no point query (an older server): stop asking it.
const missing = (e: unknown) => [404, 405].includes((e as { status?: number })?.status ?? 0);

/**
 * The full-resolution height at one point (the server's point query), or ``fallback``'s (the
 * decimated grid's) when the query fails.
 */
export async function heightAtPoint(query: Query, fallback: (x: number, y: number) => number | null,
  x: number, y: number): Promise<number | null> {
  try {
    return await query(x, y);
  } catch {
    return fallback(x, y);
  }
}

/**
 * Heights under a moving pointer: one query in flight, then the newest position asked meanwhile
 * (the ones in between are skipped, so a fast pointer never queues requests). An answer is shown
 * only while its position is still the newest; ``fallback`` answers once the server has no query.
 */
export class PointHeights {
  private pending: [number, number] | null = null;
  private latest: [number, number] | null = null;
  private busy = false;
  private unavailable = false;
  private disposed = false;

  constructor(private query: Query, private fallback: (x: number, y: number) => number | null,
    private onHeight: (x: number, y: number, z: number | null) => void) {}

  ask(x: number, y: number): void {
    this.latest = this.pending = [x, y];
    if (!this.busy) void this.next();
  }

  dispose(): void {
    this.disposed = true;
  }

  private async next(): Promise<void> {
    const p = this.pending;
    this.pending = null;
    if (!p || this.disposed) return;
    this.busy = true;
    let z: number | null;
    try {
      z = this.unavailable ? this.fallback(p[0], p[1]) : await this.query(p[0], p[1]);
    } catch (e) {
      if (missing(e)) this.unavailable = true;
      z = this.fallback(p[0], p[1]);
    }
    this.busy = false;
    if (!this.disposed && this.latest === p) this.onHeight(p[0], p[1], z);
    if (this.pending) await this.next();
  }
}
