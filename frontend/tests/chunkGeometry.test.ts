import { describe, expect, it } from "vitest";
import { chunkArrays, heightTileOf, imageTileOf, SAMPLES, tileHeight } from "../src/views/scene3d/chunkGeometry";
import { TileGrid } from "../src/views/scene3d/quadtree";

// 0.5 m cells, 1000 × 600 m from (0, 600): height_zoom 3 (256 · 0.5 · 8 = 1024 m ≥ 1000), a 0.25 m
// ortho so maxzoom 4.
const G: TileGrid = {
  west: 0, north: 600, east: 1000, south: 0, tileSize: 256,
  minzoom: 0, maxzoom: 4, heightZoom: 3, cellSize: 0.5, zMin: 0, zMax: 100,
};

/** A height tile whose sample (row r, col c) of the bordered array holds 1000 r + c. */
function tile(): Float32Array {
  const a = new Float32Array(SAMPLES * SAMPLES);
  for (let r = 0; r < SAMPLES; r++) for (let c = 0; c < SAMPLES; c++) a[r * SAMPLES + c] = 1000 * r + c;
  return a;
}

function vertex(a: ReturnType<typeof chunkArrays>, k: number): [number, number, number] {
  return [a.positions[3 * k] + a.centre[0], a.positions[3 * k + 1] + a.centre[1], a.positions[3 * k + 2] + a.centre[2]];
}

describe("chunk meshes", () => {
  it("puts a vertex on every pixel centre at the finest chunks, with the DEM's own heights", () => {
    // Zoom 6 is three below height_zoom: an eighth of tile (3, 1, 0), 32 pixels, 32 quads.
    const c = { z: 6, x: 9, y: 2 };
    expect(heightTileOf(G, c)).toEqual({ z: 3, x: 1, y: 0 });
    const a = chunkArrays(G, c, tile(), 32, 10);
    const side = 33;
    // Its first vertex is pixel (col 32, row 64) of tile (3, 1, 0), whose west edge is x = 128; the next one cell on.
    const [x, y, z] = vertex(a, 0);
    expect(x).toBeCloseTo(128 + (32 + 0.5) * 0.5, 4);
    expect(y).toBeCloseTo(600 - (64 + 0.5) * 0.5, 4);
    expect(z).toBeCloseTo(1000 * 65 + 33, 1);
    const [x1, y1] = vertex(a, side + 1);
    expect(x1 - x).toBeCloseTo(0.5, 5);
    expect(y - y1).toBeCloseTo(0.5, 5);
    expect(a.triangles).toBe(32 * 32 * 2 + 4 * 32 * 2);
  });

  it("subsamples coarser chunks to the quad count", () => {
    const a = chunkArrays(G, { z: 1, x: 1, y: 0 }, tile(), 32, 0);
    const [x0] = vertex(a, 0), [x1] = vertex(a, 1);
    expect(x1 - x0).toBeCloseTo(8 * 2, 5); // 8 pixels of 2 m
    expect(a.positions.length / 3).toBe(33 * 33 + 4 * 33);
  });

  it("shares the edge vertices of neighbours at the same zoom", () => {
    const samples = tile();
    const west = chunkArrays(G, { z: 5, x: 4, y: 1 }, samples, 32, 0);
    const east = chunkArrays(G, { z: 5, x: 5, y: 1 }, samples, 32, 0);
    for (let j = 0; j <= 32; j++) {
      const p = vertex(west, j * 33 + 32), q = vertex(east, j * 33);
      for (let i = 0; i < 3; i++) expect(p[i]).toBeCloseTo(q[i], 3);
    }
  });

  it("leaves a hole where a height is missing", () => {
    const samples = tile();
    samples[(1 + 5) * SAMPLES + 1 + 5] = NaN; // pixel (5, 5) of tile (3, 0, 0)
    const full = chunkArrays(G, { z: 6, x: 0, y: 0 }, tile(), 32, 0);
    const holed = chunkArrays(G, { z: 6, x: 0, y: 0 }, samples, 32, 0);
    expect(full.triangles - holed.triangles).toBe(8); // the four quads around that vertex
  });

  it("hangs skirts outwards below the edges", () => {
    const a = chunkArrays(G, { z: 3, x: 0, y: 0 }, tile(), 32, 0);
    const idx = a.index;
    const top = 33 * 33;
    let skirts = 0;
    for (let t = 0; t < idx.length; t += 3) {
      if (idx[t] < top && idx[t + 1] < top && idx[t + 2] < top) continue;
      skirts++;
      const [p, q, r] = [vertex(a, idx[t]), vertex(a, idx[t + 1]), vertex(a, idx[t + 2])];
      const u = [q[0] - p[0], q[1] - p[1], q[2] - p[2]], v = [r[0] - p[0], r[1] - p[1], r[2] - p[2]];
      const normal = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2]];
      const mid = [(p[0] + q[0] + r[0]) / 3 - a.centre[0], (p[1] + q[1] + r[1]) / 3 - a.centre[1]];
      expect(normal[0] * mid[0] + normal[1] * mid[1]).toBeGreaterThan(0); // away from the chunk's centre
      expect(Math.min(p[2], q[2], r[2])).toBeLessThan(Math.max(p[2], q[2], r[2]) - 1);
    }
    expect(skirts).toBe(4 * 32 * 2);
  });

  it("drapes its own image tile, or its ancestor's beyond maxzoom", () => {
    expect(imageTileOf(G, { z: 4, x: 3, y: 1 })).toEqual({ z: 4, x: 3, y: 1 });
    expect(imageTileOf(G, { z: 6, x: 13, y: 5 })).toEqual({ z: 4, x: 3, y: 1 });
    const a = chunkArrays(G, { z: 6, x: 13, y: 5 }, tile(), 32, 0);
    const us = Array.from(a.uvs.filter((_, i) => i % 2 === 0)), vs = Array.from(a.uvs.filter((_, i) => i % 2 === 1));
    // The second quarter from the west and the north of its maxzoom tile (a texel-width beyond, at most).
    expect(Math.min(...us)).toBeGreaterThan(0.25);
    expect(Math.max(...us)).toBeLessThan(0.51);
    expect(Math.min(...vs)).toBeGreaterThan(0.25);
    expect(Math.max(...vs)).toBeLessThan(0.51);
  });
});

describe("tileHeight", () => {
  it("is the sample at a pixel centre and bilinear between", () => {
    const t = { z: 3, x: 0, y: 0 };
    expect(tileHeight(G, t, tile(), 0.25, 599.75)).toBeCloseTo(1000 + 1, 3); // pixel (0, 0)
    expect(tileHeight(G, t, tile(), 0.5, 599.75)).toBeCloseTo(1001.5, 3);
    expect(tileHeight(G, t, tile(), 0.25, 599.5)).toBeCloseTo(1501, 3);
    expect(tileHeight(G, t, tile(), 500, 300)).toBeNull();
  });
});
