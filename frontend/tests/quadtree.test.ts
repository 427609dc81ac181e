import { describe, expect, it } from "vitest";
import {
  Camera, chunkBounds, chunkError, children, cover, finestZoom, key, matrixSize, screenError, select, TileGrid,
} from "../src/views/scene3d/quadtree";

// A HiRISE-like grid: 1 m cells, 6000 × 20000 m, origin (1000, 50000); 256-pixel tiles, so zoom 0 is one
// tile of 256 · 2^7 = 32768 m, height_zoom 7 and, with a 25 cm ortho, maxzoom 9.
const G: TileGrid = {
  west: 1000, north: 50000, east: 7000, south: 30000, tileSize: 256,
  minzoom: 0, maxzoom: 9, heightZoom: 7, cellSize: 1, zMin: -100, zMax: 100,
};
const QUADS = 32;

function above(x: number, y: number, h: number): Camera {
  return { eye: [x, y, h], fovY: Math.PI / 4, viewportHeight: 600 };
}

describe("tile addressing", () => {
  it("halves the resolution per zoom and keeps the DEM origin as every matrix's corner", () => {
    expect(chunkBounds(G, { z: 7, x: 0, y: 0 })).toEqual([1000, 50000 - 256, 1256, 50000]);
    expect(chunkBounds(G, { z: 8, x: 3, y: 1 })).toEqual([1000 + 384, 50000 - 256, 1000 + 512, 50000 - 128]);
    expect(chunkBounds(G, { z: 0, x: 0, y: 0 })).toEqual([1000, 50000 - 32768, 1000 + 32768, 50000]);
  });

  it("sizes each matrix as ceil(extent / span), beyond maxzoom too", () => {
    expect(matrixSize(G, 0)).toEqual([1, 1]);
    expect(matrixSize(G, 7)).toEqual([24, 79]); // 6000 / 256 = 23.4, 20000 / 256 = 78.1
    expect(matrixSize(G, 12)).toEqual([750, 2500]); // 8 m tiles
  });

  it("drops the children that lie outside the matrix", () => {
    // Zoom 7 has 24 columns: tile 11 at zoom 6 has columns 22 and 23 below it, both inside.
    expect(children(G, { z: 6, x: 11, y: 0 }).map(key)).toEqual(["7/22/0", "7/23/0", "7/22/1", "7/23/1"]);
    expect(children(G, { z: 6, x: 11, y: 39 }).map(key)).toEqual(["7/22/78", "7/23/78"]); // rows 0..78
  });

  it("reaches the DEM's cell size below height_zoom and the ortho's pixel at maxzoom", () => {
    expect(finestZoom(G, QUADS)).toBe(10); // 256 / 32 = 8 pixels a quad at height_zoom: three zooms more
    expect(chunkError(G, 10, QUADS)).toBe(1);
    expect(chunkError(G, 7, QUADS)).toBe(8);
    expect(finestZoom({ ...G, maxzoom: 12 }, QUADS)).toBe(12); // an ortho 16 × finer than the DEM
    expect(chunkError(G, 12, QUADS)).toBe(1); // never below a cell: the mesh has no more vertices
  });
});

describe("screen-space error selection", () => {
  it("projects the error: twice as far, half as many pixels", () => {
    const c = { z: 7, x: 2, y: 3 };
    const [w, s, e] = chunkBounds(G, c);
    const near = screenError(G, c, above((w + e) / 2, s - 100, 100), QUADS);
    const far = screenError(G, c, above((w + e) / 2, s - 200, 100 + 2 * 100), QUADS);
    expect(near).toBeGreaterThan(0);
    expect(far / near).toBeCloseTo(Math.hypot(100, 0) / Math.hypot(200, 200), 5);
  });

  it("is fine near the camera and coarse far away, within the budget", () => {
    const sel = select(G, above(3000, 40000, 150), { quads: QUADS, threshold: 4, maxChunks: 150 });
    expect(sel.leaves.length).toBeLessThanOrEqual(150);
    const zoomAt = (x: number, y: number) => sel.leaves.find((c) => {
      const [w, s, e, n] = chunkBounds(G, c);
      return x >= w && x < e && y >= s && y < n;
    })!.z;
    expect(zoomAt(3000, 40000)).toBe(finestZoom(G, QUADS));
    expect(zoomAt(6500, 31000)).toBeLessThan(zoomAt(3000, 40000) - 3);
  });

  it("covers the terrain once: the leaves tile the root without overlap", () => {
    const sel = select(G, above(2000, 45000, 500), { quads: QUADS, threshold: 2, maxChunks: 300 });
    const area = sel.leaves.reduce((a, c) => a + 4 ** -c.z, 0);
    // Leaves outside the matrix are dropped, so the sum is at most the root's area and covers the DEM.
    expect(area).toBeLessThanOrEqual(1 + 1e-12);
    expect(area).toBeGreaterThanOrEqual((6000 * 20000) / 32768 ** 2);
    const keys = new Set(sel.leaves.map(key));
    for (const c of sel.leaves) {
      for (let z = c.z - 1, x = c.x >> 1, y = c.y >> 1; z >= 0; z--, x >>= 1, y >>= 1) {
        expect(keys.has(`${z}/${x}/${y}`)).toBe(false);
        expect(sel.internal.has(`${z}/${x}/${y}`)).toBe(true);
      }
    }
  });

  it("keeps within a tight budget by refining the largest errors first", () => {
    const sel = select(G, above(3000, 40000, 50), { quads: QUADS, threshold: 1, maxChunks: 40 });
    expect(sel.leaves.length).toBeLessThanOrEqual(40);
    expect(sel.leaves.length).toBeGreaterThan(30);
  });

  it("draws the rover's footprint at the finest zoom even from far away and past the budget", () => {
    const rover = { x: 5555.5, y: 33333.3, r: 2 };
    const sel = select(G, above(1000, 50000, 30000), { quads: QUADS, threshold: 4, maxChunks: 10, focus: [rover] });
    const under = sel.leaves.filter((c) => {
      const [w, s, e, n] = chunkBounds(G, c);
      return rover.x + rover.r > w && rover.x - rover.r < e && rover.y + rover.r > s && rover.y - rover.r < n;
    });
    expect(under.length).toBeGreaterThan(0);
    for (const c of under) expect(c.z).toBe(finestZoom(G, QUADS));
    for (const c of under) expect(sel.forced.has(key(c))).toBe(true);
    // Forced chunks load first.
    const order = [...sel.leaves].sort((a, b) => sel.priority.get(key(b))! - sel.priority.get(key(a))!);
    expect(sel.forced.has(key(order[0]))).toBe(true);
  });

  it("does not refine what is outside the frustum", () => {
    // A plane x ≤ 2000 (inside where -x + 2000 ≥ 0): the east of the terrain is not seen.
    const cam = { ...above(1500, 40000, 100), planes: [[-1, 0, 0, 2000]] as [number, number, number, number][] };
    const sel = select(G, cam, { quads: QUADS, threshold: 4, maxChunks: 300 });
    const east = sel.leaves.filter((c) => chunkBounds(G, c)[0] > 2000);
    for (const c of east) expect(sel.internal.has(`${c.z - 1}/${c.x >> 1}/${c.y >> 1}`)).toBe(true);
    expect(Math.max(...east.map((c) => c.z))).toBeLessThanOrEqual(Math.max(...sel.leaves.map((c) => c.z)) - 2);
  });
});

describe("cover", () => {
  const sel = select(G, above(3000, 40000, 150), { quads: QUADS, threshold: 4, maxChunks: 80 });

  it("is every leaf when all are loaded", () => {
    expect(cover(G, sel, () => true).map(key).sort()).toEqual(sel.leaves.map(key).sort());
  });

  it("falls back to the loaded ancestor where a leaf is missing, never mixing it with its descendants", () => {
    const missing = sel.leaves[sel.leaves.length - 1]; // a finest one
    const below = (k: string) => { // the missing leaf or one of its descendants
      const [z, x, y] = k.split("/").map(Number);
      return z >= missing.z && x >> (z - missing.z) === missing.x && y >> (z - missing.z) === missing.y;
    };
    const drawn = cover(G, sel, (k) => !below(k));
    const keys = new Set(drawn.map(key));
    expect(keys.has(key(missing))).toBe(false);
    expect(keys.has(`${missing.z - 1}/${missing.x >> 1}/${missing.y >> 1}`)).toBe(true);
    for (const c of drawn) {
      for (let z = c.z - 1, x = c.x >> 1, y = c.y >> 1; z >= 0; z--, x >>= 1, y >>= 1) expect(keys.has(`${z}/${x}/${y}`)).toBe(false);
    }
  });

  it("lets loaded children stand in for a missing leaf rather than a coarser ancestor", () => {
    const leaf = sel.leaves[0]; // a coarse one, far from the camera
    const kids = children(G, leaf).map(key);
    const drawn = cover(G, sel, (k) => k !== key(leaf) && (kids.includes(k) || sel.leaves.some((c) => key(c) === k)));
    const keys = new Set(drawn.map(key));
    expect(keys.has(key(leaf))).toBe(false);
    for (const k of kids) expect(keys.has(k)).toBe(true);
    expect(drawn.length).toBe(sel.leaves.length - 1 + kids.length);
  });

  it("draws nothing until the root is loaded, if nothing below is", () => {
    expect(cover(G, sel, () => false)).toEqual([]);
    expect(cover(G, sel, (k) => k === "0/0/0").map(key)).toEqual(["0/0/0"]);
  });
});
