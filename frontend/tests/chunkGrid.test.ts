import { describe, expect, it } from "vitest";
import type { TileMatrixSet, TilesInfo } from "../src/api/heightTiles";
import { gridOf } from "../src/views/scene3d/chunks";
import { chunkBounds, finestZoom, matrixSize } from "../src/views/scene3d/quadtree";

// The answer of GET .../tilematrixset for the default synthetic terrain (100 m at 0.1 m cells, as
// morecantile writes it, trimmed to the fields read) and its TilesInfo.
const TILES: TilesInfo = {
  tile_size: 256, minzoom: 0, maxzoom: 2, height_zoom: 2, layers: ["hillshade"], formats: { hillshade: "png" },
  tms: "/api/terrains/1/v/0/tilematrixset", image: "/i/{layer}/{z}/{x}/{y}.{format}", heights: "/h/{z}/{x}/{y}.f32",
};
const matrix = (z: number, cell: number, n: number) => ({
  id: String(z), cellSize: cell, pointOfOrigin: [0, 100] as [number, number], tileWidth: 256, tileHeight: 256,
  matrixWidth: n, matrixHeight: n,
});
// Only the fields the grid reads: a TileMatrixSet in the schema has more (crs, scaleDenominator, ...).
const TMS = { tileMatrices: [matrix(0, 0.4, 1), matrix(1, 0.2, 2), matrix(2, 0.1, 4)] } as unknown as TileMatrixSet;

describe("the quadtree's grid from a TileMatrixSet", () => {
  const g = gridOf(TILES, TMS, [0, 0, 100, 100], [-1.5, 1.4]);

  it("takes the origin, the DEM's cell size and the zooms from it", () => {
    expect([g.west, g.north, g.east, g.south]).toEqual([0, 100, 100, 0]);
    expect(g.cellSize).toBeCloseTo(0.1, 12);
    expect([g.minzoom, g.maxzoom, g.heightZoom]).toEqual([0, 2, 2]);
  });

  it("agrees with every matrix of the TileMatrixSet", () => {
    for (const m of TMS.tileMatrices) {
      expect(matrixSize(g, Number(m.id))).toEqual([m.matrixWidth, m.matrixHeight]);
      const [w, , e, n] = chunkBounds(g, { z: Number(m.id), x: 0, y: 0 });
      expect([w, n]).toEqual(m.pointOfOrigin);
      expect(e - w).toBeCloseTo(256 * m.cellSize, 9);
    }
  });

  it("goes four zooms below height_zoom with 16-quad chunks", () => {
    expect(finestZoom(g, 16)).toBe(6);
  });
});
