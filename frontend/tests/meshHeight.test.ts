// What is draped on the 3D terrain lies on the mesh drawn (issue 24: on the mission terrain the path
// ribbon vanished for metres at a 6 m scarp, where a chunk with 4 m between its vertices cuts the
// corner above the DEM's cells). The mesh's height is checked against the triangles chunkArrays
// itself builds: at every vertex, and at the centroid of every top triangle (the mean of its corners).
import { describe, expect, it } from "vitest";
import { chunkArrays, meshHeight, SAMPLES, tileHeight } from "../src/views/scene3d/chunkGeometry";
import { TileGrid } from "../src/views/scene3d/quadtree";

// 1 m cells, 1024 m a side from (0, 1024): height_zoom 2, a 0.25 m ortho so maxzoom 4.
const G: TileGrid = { west: 0, north: 1024, east: 1024, south: 0, tileSize: 256,
  minzoom: 0, maxzoom: 4, heightZoom: 2, cellSize: 1, zMin: 0, zMax: 100 };
const QUADS = 16;

/** A height tile with rolling ground and a scarp of ``step`` metres between two rows. */
function tile(step: number): Float32Array {
  const a = new Float32Array(SAMPLES * SAMPLES);
  for (let r = 0; r < SAMPLES; r++) for (let c = 0; c < SAMPLES; c++)
    a[r * SAMPLES + c] = 20 + Math.sin(c / 9) * 2 + Math.cos(r / 13) + (r > 101 ? step : 0);
  return a;
}

function corners(a: ReturnType<typeof chunkArrays>, t: number): [number, number, number][] {
  return [0, 1, 2].map((m) => {
    const k = a.index[3 * t + m];
    return [a.positions[3 * k] + a.centre[0], a.positions[3 * k + 1] + a.centre[1], a.positions[3 * k + 2] + a.centre[2]];
  });
}

describe("meshHeight", () => {
  const samples = tile(6);
  for (const c of [{ z: 2, x: 1, y: 2 }, { z: 3, x: 2, y: 5 }, { z: 4, x: 5, y: 11 }]) {
    it(`lies on chunk ${c.z}/${c.x}/${c.y}'s own triangles`, () => {
      const a = chunkArrays(G, c, samples, QUADS, 0);
      const top = 2 * QUADS * QUADS; // the first triangles are the top surface, the skirts after
      expect(a.triangles).toBeGreaterThan(top);
      for (let t = 0; t < top; t++) {
        const p = corners(a, t);
        for (const [x, y, z] of p) expect(meshHeight(G, c, samples, QUADS, x, y)).toBeCloseTo(z, 3);
        const [x, y, z] = [0, 1, 2].map((i) => (p[0][i] + p[1][i] + p[2][i]) / 3);
        expect(meshHeight(G, c, samples, QUADS, x, y)).toBeCloseTo(z, 3);
      }
    });
  }

  it("cuts across a scarp that the DEM has between two of its vertices", () => {
    // Zoom 2 (height_zoom): vertices every 16 cells; rows 101 and 102 of the bordered tile are 6 m apart.
    const c = { z: 2, x: 0, y: 0 };
    const x = 40.5, below = 1024 - 100.5, above = 1024 - 101.5; // the pixel centres on either side
    const dem = [tileHeight(G, c, samples, x, below)!, tileHeight(G, c, samples, x, above)!];
    expect(dem[1] - dem[0]).toBeGreaterThan(5.5);
    const mesh = [meshHeight(G, c, samples, QUADS, x, below)!, meshHeight(G, c, samples, QUADS, x, above)!];
    // Across one cell the mesh rises a sixteenth of the scarp, not all of it: a ramp over 16 m.
    expect(Math.abs(mesh[1] - mesh[0])).toBeLessThan(1.0);
    expect(mesh[0]).toBeGreaterThan(dem[0] + 1); // above the foot of the scarp: what is draped there must follow the mesh
  });
});
