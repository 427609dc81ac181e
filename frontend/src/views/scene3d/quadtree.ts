// Which terrain chunks to draw: a quadtree over the terrain's TileMatrixSet (docs/tiles.md), refined
// by screen-space error within a chunk budget. Pure TypeScript (no three.js), so Vitest tests it.
//
// A chunk (z, x, y) covers tile (z, x, y) of the TileMatrixSet; every zoom shares the DEM's origin
// and halves the resolution, so its children are (z+1, 2x..2x+1, 2y..2y+1). Chunks go below
// height_zoom (the DEM's cell size) because a chunk mesh has fewer quads than its tile has pixels:
// a chunk at height_zoom + log2(256 / quads) is the first whose vertices are DEM cells.

export interface TileGrid {
  west: number; // the matrices' top-left corner: the DEM's outer (west, north) corner
  north: number;
  east: number; // the DEM's other bounds: matrix sizes beyond maxzoom, and the data's extent
  south: number;
  tileSize: number; // pixels on a tile's side (256)
  minzoom: number;
  maxzoom: number; // the finest image tiles
  heightZoom: number; // the zoom whose resolution is the DEM's cell size
  cellSize: number; // metres per pixel at heightZoom
  zMin: number; // height range of the whole terrain, for the distance to a chunk's box
  zMax: number;
}

export interface Chunk { z: number; x: number; y: number }

export const key = (c: Chunk): string => `${c.z}/${c.x}/${c.y}`;

export function parseKey(k: string): Chunk {
  const [z, x, y] = k.split("/").map(Number);
  return { z, x, y };
}

/** Metres per tile pixel at zoom ``z`` (any zoom, even beyond maxzoom). */
export const resolution = (g: TileGrid, z: number): number => g.cellSize * 2 ** (g.heightZoom - z);

/** Tiles across and down at zoom ``z``: ceil(extent / span), as the TileMatrixSet has it. */
export function matrixSize(g: TileGrid, z: number): [number, number] {
  const span = g.tileSize * resolution(g, z), eps = 1e-9;
  return [Math.max(1, Math.ceil(((g.east - g.west) / span) * (1 - eps))),
    Math.max(1, Math.ceil(((g.north - g.south) / span) * (1 - eps)))];
}

/** ``[west, south, east, north]`` of a chunk in terrain coordinates. */
export function chunkBounds(g: TileGrid, c: Chunk): [number, number, number, number] {
  const span = g.tileSize * resolution(g, c.z);
  const w = g.west + c.x * span, n = g.north - c.y * span;
  return [w, n - span, w + span, n];
}

/** The finest chunk zoom: DEM cells as vertices, and the ortho's pixels as texels. */
export function finestZoom(g: TileGrid, quads: number): number {
  return Math.max(g.maxzoom, g.heightZoom + Math.round(Math.log2(g.tileSize / quads)));
}

/** Geometric error of a chunk, metres: the spacing of its mesh's vertices (never below a cell). */
export function chunkError(g: TileGrid, z: number, quads: number): number {
  return Math.max(g.cellSize, (g.tileSize / quads) * resolution(g, z));
}

export function children(g: TileGrid, c: Chunk): Chunk[] {
  const [w, h] = matrixSize(g, c.z + 1);
  const out: Chunk[] = [];
  for (let dy = 0; dy < 2; dy++) for (let dx = 0; dx < 2; dx++) {
    const x = 2 * c.x + dx, y = 2 * c.y + dy;
    if (x < w && y < h) out.push({ z: c.z + 1, x, y });
  }
  return out;
}

export function parent(c: Chunk): Chunk {
  return { z: c.z - 1, x: c.x >> 1, y: c.y >> 1 };
}

/** What the camera sees, in terrain coordinates (not the shifted world of the GPU). */
export interface Camera {
  eye: [number, number, number];
  fovY: number; // vertical field of view, radians
  viewportHeight: number; // pixels
  planes?: [number, number, number, number][]; // frustum: inside where a·x + b·y + c·z + d ≥ 0
}

export interface Options {
  quads: number; // quads on a chunk mesh's side
  threshold: number; // split while the projected error exceeds this many pixels
  maxChunks: number; // the budget
  focus?: { x: number; y: number; r: number }[]; // discs drawn at the finest zoom (the rover)
}

export interface Selection {
  leaves: Chunk[]; // the chunks wanted, coarse to fine
  internal: Set<string>; // the split chunks (ancestors of the leaves)
  priority: Map<string, number>; // of each leaf, for the load order: larger first
  forced: Set<string>; // leaves under a focus disc
  hidden: Set<string>; // leaves outside the frustum: nothing needs to stand in for them while they load
  errors: Map<string, number>; // screen error of every chunk looked at, leaf or split (Infinity: forced, 0: out of sight)
}

/** Distance from ``eye`` to a chunk's box (its bounds × the terrain's height range). */
export function distanceToChunk(g: TileGrid, c: Chunk, eye: [number, number, number]): number {
  const [w, s, e, n] = chunkBounds(g, c);
  const dx = Math.max(w - eye[0], 0, eye[0] - e), dy = Math.max(s - eye[1], 0, eye[1] - n);
  const dz = Math.max(g.zMin - eye[2], 0, eye[2] - g.zMax);
  return Math.hypot(dx, dy, dz);
}

/** The chunk's error in screen pixels (Infinity with the eye inside its box). */
export function screenError(g: TileGrid, c: Chunk, cam: Camera, quads: number): number {
  const d = distanceToChunk(g, c, cam.eye);
  if (d <= 0) return Infinity;
  return (chunkError(g, c.z, quads) * cam.viewportHeight) / (2 * d * Math.tan(cam.fovY / 2));
}

/** False when the chunk's box lies wholly outside one frustum plane. */
export function visible(g: TileGrid, c: Chunk, planes: Camera["planes"]): boolean {
  if (!planes) return true;
  const [w, s, e, n] = chunkBounds(g, c);
  for (const [a, b, cc, d] of planes) {
    // The box corner furthest along the plane's normal: if even it is outside, all are.
    const x = a >= 0 ? e : w, y = b >= 0 ? n : s, z = cc >= 0 ? g.zMax : g.zMin;
    if (a * x + b * y + cc * z + d < 0) return false;
  }
  return true;
}

function touches(g: TileGrid, c: Chunk, f: { x: number; y: number; r: number }): boolean {
  const [w, s, e, n] = chunkBounds(g, c);
  const dx = Math.max(w - f.x, 0, f.x - e), dy = Math.max(s - f.y, 0, f.y - n);
  return dx * dx + dy * dy <= f.r * f.r;
}

/**
 * Refine from the minzoom tiles, always splitting the leaf with the largest screen error first, so
 * the budget is spent where the error is largest; chunks under a focus disc split first and
 * regardless of the budget (the ground under the rover is always drawn at the finest zoom).
 */
export function select(g: TileGrid, cam: Camera, o: Options): Selection {
  const finest = finestZoom(g, o.quads);
  const focus = o.focus ?? [];
  const forcedOf = (c: Chunk) => focus.some((f) => touches(g, c, f));
  const [w0, h0] = matrixSize(g, g.minzoom);
  const leaves = new Map<string, Chunk>();
  const priority = new Map<string, number>();
  const forced = new Set<string>();
  const hidden = new Set<string>();
  const errors = new Map<string, number>();
  const internal = new Set<string>();
  const queue: { c: Chunk; p: number }[] = []; // few hundred entries: a sorted array will do
  const add = (c: Chunk) => {
    const k = key(c), f = forcedOf(c);
    const seen = visible(g, c, cam.planes);
    const p = f ? Infinity : seen ? screenError(g, c, cam, o.quads) : 0;
    leaves.set(k, c);
    errors.set(k, p);
    priority.set(k, f ? 1e12 - c.z : seen ? Math.min(p, 1e9) : -1);
    if (f) forced.add(k);
    if (!f && !seen) hidden.add(k);
    if (c.z < finest && (f || (seen && p > o.threshold))) queue.push({ c, p });
  };
  for (let y = 0; y < h0; y++) for (let x = 0; x < w0; x++) add({ z: g.minzoom, x, y });
  while (queue.length) {
    queue.sort((a, b) => a.p - b.p);
    const { c, p } = queue.pop()!;
    const kids = children(g, c);
    if (p !== Infinity && leaves.size - 1 + kids.length > o.maxChunks) continue; // a smaller split may fit
    const k = key(c);
    leaves.delete(k); priority.delete(k); forced.delete(k); hidden.delete(k);
    internal.add(k);
    for (const kid of kids) add(kid);
  }
  const list = [...leaves.values()].sort((a, b) => a.z - b.z);
  return { leaves: list, internal, priority, forced, hidden, errors };
}

/**
 * The chunks to load, most urgent first, of those ``missing``: the wanted leaves and the split chunks
 * above them. A split chunk stands in for its children until all four can be drawn (cover), so the
 * unit of refinement is a chunk's four children, ranked by the screen error of the parent they
 * replace (the worst-looking stand-in first: the rover's ground, then what is nearest the camera),
 * coarser first at equal rank. The ground where the camera looks thus refines zoom by zoom, instead
 * of the whole terrain's coarsest tile standing in for everything until the last far leaf has
 * arrived (4.5 s of 64 m texels on the mission terrain at 1280 × 720). Out of sight, a leaf comes
 * last and a split chunk with no leaf in sight not at all.
 */
export function loadOrder(sel: Selection, missing: (k: string) => boolean): string[] {
  const seen = new Set<string>(); // split chunks with a leaf in sight below them
  for (const leaf of sel.leaves) {
    if (sel.hidden.has(key(leaf))) continue;
    for (let c = parent(leaf); sel.internal.has(key(c)) && !seen.has(key(c)); c = parent(c)) seen.add(key(c));
  }
  const rank = (c: Chunk) => (c.z === 0 ? Infinity : sel.errors.get(key(parent(c))) ?? Infinity);
  const candidates: { k: string; z: number; r: number }[] = [];
  for (const c of sel.leaves) {
    const k = key(c);
    if (missing(k)) candidates.push({ k, z: c.z, r: sel.hidden.has(k) ? -1 : rank(c) });
  }
  for (const k of seen) {
    if (!missing(k)) continue;
    const c = parseKey(k);
    candidates.push({ k, z: c.z, r: rank(c) });
  }
  return candidates.sort((a, b) => b.r - a.r || a.z - b.z).map((c) => c.k);
}

/**
 * The chunks to draw now: each wanted leaf once it is loaded, or else its loaded children or
 * grandchildren (left from a closer look: more detail than needed, but no hole); where a split
 * chunk's descendants cannot all be drawn, the split chunk itself when it is loaded (never a chunk
 * together with its descendants, which would overlap). Nothing where none of that is loaded.
 */
export function cover(g: TileGrid, sel: Selection, loaded: (k: string) => boolean): Chunk[] {
  const finer = (c: Chunk, depth: number): Chunk[] | null => {
    if (loaded(key(c))) return [c];
    if (depth === 0) return null;
    const parts: Chunk[] = [];
    for (const kid of children(g, c)) {
      const part = finer(kid, depth - 1);
      if (!part) return null;
      parts.push(...part);
    }
    return parts;
  };
  const walk = (c: Chunk): Chunk[] | null => {
    const k = key(c);
    if (sel.internal.has(k)) {
      const parts: Chunk[] = [];
      let whole = true;
      for (const kid of children(g, c)) {
        const part = walk(kid);
        if (!part) { whole = false; break; }
        parts.push(...part);
      }
      if (whole) return parts;
      return loaded(k) ? [c] : null;
    }
    // Out of sight, a leaf still loading needs nothing in its place.
    return finer(c, 2) ?? (sel.hidden.has(k) ? [] : null);
  };
  const [w0, h0] = matrixSize(g, g.minzoom);
  const out: Chunk[] = [];
  for (let y = 0; y < h0; y++) for (let x = 0; x < w0; x++) out.push(...(walk({ z: g.minzoom, x, y }) ?? []));
  return out;
}
