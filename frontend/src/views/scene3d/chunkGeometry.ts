// The vertex arrays of one terrain chunk, from its height tile (258 × 258 float32: the tile's 256²
// pixel centres and a one-pixel border, row 0 north, NaN = nodata; docs/tiles.md). Pure TypeScript,
// so Vitest checks the arithmetic; chunks.ts wraps the arrays in three.js objects.
import { Chunk, chunkBounds, chunkError, resolution, TileGrid } from "./quadtree";
import { gridShades } from "./relief";

export const SAMPLES = 258; // a height tile's side, border included

/** The height tile a chunk's vertices come from: its own, or its ancestor's at height_zoom. */
export function heightTileOf(g: TileGrid, c: Chunk): Chunk {
  const d = Math.max(0, c.z - g.heightZoom);
  return { z: c.z - d, x: c.x >> d, y: c.y >> d };
}

/** The image tile a chunk drapes: its own, or its ancestor's at maxzoom. */
export function imageTileOf(g: TileGrid, c: Chunk): Chunk {
  const d = Math.max(0, c.z - g.maxzoom);
  return { z: c.z - d, x: c.x >> d, y: c.y >> d };
}

export interface ChunkArrays {
  positions: Float32Array; // metres, relative to ``centre`` (float32 keeps sub-millimetres)
  uvs: Float32Array; // in the image tile, v = 0 at its north edge (textures are not flipped)
  shades: Float32Array; // relief brightness per vertex (relief.ts); a skirt's is its edge vertex's
  index: Uint16Array | Uint32Array;
  centre: [number, number, number]; // terrain coordinates of the mesh's origin
  triangles: number;
  zMin: number; // heights of the valid vertices (NaN when there is none)
  zMax: number;
}

/**
 * One vertex per sampled pixel centre of the chunk's part of its height tile, plus the next row
 * and column (the tile's border, or the next pixel inside it), so neighbours at the same zoom share
 * their edge vertices; a quad where every corner has a height; a skirt hanging ``skirt`` metres
 * below every valid edge segment, hiding the cracks against a neighbour at another zoom.
 */
export function chunkArrays(g: TileGrid, c: Chunk, samples: Float32Array, quads: number, zBase: number): ChunkArrays {
  const t = heightTileOf(g, c);
  const d = c.z - t.z;
  const pixels = Math.max(1, g.tileSize >> d); // of the height tile under this chunk
  const step = Math.max(1, pixels / quads), q = pixels / step;
  const col0 = (c.x - (t.x << d)) * pixels, row0 = (c.y - (t.y << d)) * pixels;
  const res = resolution(g, t.z);
  const [tw, , , tn] = chunkBounds(g, t);
  const img = chunkBounds(g, imageTileOf(g, c));
  const [w, s, e, n] = chunkBounds(g, c);
  const cx = (w + e) / 2, cy = (s + n) / 2;
  const side = q + 1, top = side * side;
  const positions = new Float32Array((top + 4 * side) * 3);
  const uvs = new Float32Array((top + 4 * side) * 2);
  const valid = new Uint8Array(top);
  let zMin = Infinity, zMax = -Infinity;
  for (let j = 0; j < side; j++) {
    const row = row0 + j * step, y = tn - (row + 0.5) * res;
    for (let i = 0; i < side; i++) {
      const col = col0 + i * step, x = tw + (col + 0.5) * res;
      const z = samples[(row + 1) * SAMPLES + col + 1];
      const k = j * side + i;
      const ok = !Number.isNaN(z);
      valid[k] = ok ? 1 : 0;
      if (ok) { zMin = Math.min(zMin, z); zMax = Math.max(zMax, z); }
      positions[3 * k] = x - cx;
      positions[3 * k + 1] = y - cy;
      positions[3 * k + 2] = ok ? z - zBase : 0;
      uvs[2 * k] = (x - img[0]) / (img[2] - img[0]);
      uvs[2 * k + 1] = (img[3] - y) / (img[3] - img[1]);
    }
  }
  const shades = new Float32Array(top + 4 * side);
  shades.set(gridShades(samples, { width: SAMPLES, height: SAMPLES, row0: row0 + 1, col0: col0 + 1, step,
    rows: side, cols: side, dx: res, dy: res }));
  const index: number[] = [];
  for (let j = 0; j < q; j++) {
    for (let i = 0; i < q; i++) {
      const a = j * side + i, b = a + 1, dd = a + side, ee = dd + 1;
      if (valid[a] && valid[b] && valid[dd] && valid[ee]) index.push(a, dd, b, b, dd, ee);
    }
  }
  // The boundary counter-clockwise seen from above (south edge west to east, then east, north,
  // west), so each skirt faces outwards: the outside is on the right of the direction of travel.
  const depth = 4 * chunkError(g, c.z, quads);
  const loops: number[][] = [[], [], [], []];
  for (let i = 0; i < side; i++) {
    loops[0].push(q * side + i);
    loops[1].push((q - i) * side + q);
    loops[2].push(q - i);
    loops[3].push(i * side);
  }
  let next = top;
  for (const loop of loops) {
    const first = next;
    for (const k of loop) {
      positions.set([positions[3 * k], positions[3 * k + 1], positions[3 * k + 2] - depth], 3 * next);
      uvs.set([uvs[2 * k], uvs[2 * k + 1]], 2 * next);
      shades[next] = shades[k];
      next++;
    }
    for (let m = 0; m + 1 < loop.length; m++) {
      const p = loop[m], r = loop[m + 1], pl = first + m, rl = first + m + 1;
      if (valid[p] && valid[r]) index.push(p, pl, r, r, pl, rl);
    }
  }
  const vertices = top + 4 * side;
  return {
    positions, uvs, shades, index: vertices > 65535 ? Uint32Array.from(index) : Uint16Array.from(index),
    centre: [cx, cy, zBase], triangles: index.length / 3,
    zMin: zMin === Infinity ? NaN : zMin, zMax: zMax === -Infinity ? NaN : zMax,
  };
}

/**
 * The height at terrain (x, y) from a height tile of zoom ``t.z``, bilinear between pixel centres
 * (the border gives the centres just outside the tile); null off the tile or on nodata.
 */
export function tileHeight(g: TileGrid, t: Chunk, samples: Float32Array, x: number, y: number): number | null {
  const res = resolution(g, t.z);
  const [tw, , , tn] = chunkBounds(g, t);
  const fc = (x - tw) / res - 0.5 + 1, fr = (tn - y) / res - 0.5 + 1; // in the bordered array
  if (!(fc >= 0 && fr >= 0 && fc <= SAMPLES - 1 && fr <= SAMPLES - 1)) return null;
  const c = Math.min(SAMPLES - 2, Math.floor(fc)), r = Math.min(SAMPLES - 2, Math.floor(fr));
  const tc = fc - c, tr = fr - r;
  let z = 0;
  for (const [dr, dc, wgt] of [[0, 0, (1 - tr) * (1 - tc)], [0, 1, (1 - tr) * tc], [1, 0, tr * (1 - tc)], [1, 1, tr * tc]]) {
    if (wgt === 0) continue;
    const v = samples[(r + dr) * SAMPLES + c + dc];
    if (Number.isNaN(v)) return null;
    z += wgt * v;
  }
  return z;
}

/**
 * The height of the chunk's mesh at terrain (x, y): the triangle of chunkArrays' quads (split from
 * its north-east to its south-west corner) under the point, its vertices' heights interpolated. A
 * chunk coarser than the DEM's cells cuts across its ridges and steps (4 m between vertices at the
 * mission terrain's zoom 8, over a 6 m scarp), so what is draped follows the surface drawn, not the
 * DEM under it. Null on a quad with a vertex without height.
 */
export function meshHeight(g: TileGrid, c: Chunk, samples: Float32Array, quads: number, x: number, y: number): number | null {
  const t = heightTileOf(g, c);
  const d = c.z - t.z;
  const pixels = Math.max(1, g.tileSize >> d);
  const step = Math.max(1, pixels / quads), q = pixels / step;
  const col0 = (c.x - (t.x << d)) * pixels, row0 = (c.y - (t.y << d)) * pixels;
  const res = resolution(g, t.z);
  const [tw, , , tn] = chunkBounds(g, t);
  const fi = ((x - tw) / res - 0.5 - col0) / step, fj = ((tn - y) / res - 0.5 - row0) / step;
  const i = Math.min(q - 1, Math.max(0, Math.floor(fi))), j = Math.min(q - 1, Math.max(0, Math.floor(fj)));
  const u = fi - i, v = fj - j;
  const at = (di: number, dj: number) => samples[(row0 + (j + dj) * step + 1) * SAMPLES + col0 + (i + di) * step + 1];
  const za = at(0, 0), zb = at(1, 0), zd = at(0, 1), ze = at(1, 1);
  if ([za, zb, zd, ze].some(Number.isNaN)) return null;
  return u + v <= 1 ? za + u * (zb - za) + v * (zd - za) : ze + (1 - u) * (zd - ze) + (1 - v) * (zb - ze);
}
