import type { Heights } from "../api/client";

/**
 * The terrain height at world (x, y), bilinear between cell centres as the backend samples it
 * (DESIGN §3), holding the edge value in the half cell between the outermost centres and the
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
