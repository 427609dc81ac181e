import { describe, expect, it } from "vitest";
import type { TileMatrixSet } from "../src/api/client";
import { gridOptions, tileUrl } from "../src/views/overhead/tileGrid";

// What the server's TileMatrixSet of a 100 m × 50 m terrain with 0.5 m cells and a 0.125 m ortho
// looks like (wits.terrain.tiling, trimmed to the fields the grid reads), matrices out of order.
const matrix = (id: number, cellSize: number, w: number, h: number) => ({
  id: String(id), cellSize, cornerOfOrigin: "topLeft", pointOfOrigin: [1000, 2050] as [number, number],
  tileWidth: 256, tileHeight: 256, matrixWidth: w, matrixHeight: h });
// Only the fields the grid reads: a TileMatrixSet in the schema has more (crs, scaleDenominator, ...).
const tms = (t: object) => t as TileMatrixSet;
const TMS = tms({ orderedAxes: ["E", "N"], tileMatrices: [matrix(2, 0.125, 4, 2), matrix(0, 0.5, 1, 1), matrix(1, 0.25, 2, 1)] });

describe("gridOptions", () => {
  it("takes the origin, the resolutions by zoom and the tile size from the matrices", () => {
    const g = gridOptions(TMS);
    expect(g.origin).toEqual([1000, 2050]);
    expect(g.resolutions).toEqual([0.5, 0.25, 0.125]);
    expect(g.tileSize).toEqual([256, 256]);
    expect(g.sizes).toEqual([[1, 1], [2, 1], [4, 2]]);
  });

  it("puts x first when the CRS lists the northing first", () => {
    const northFirst = tms({ orderedAxes: ["N", "E"], tileMatrices: [{ ...matrix(0, 1, 1, 1), pointOfOrigin: [2050, 1000] as [number, number] }] });
    expect(gridOptions(northFirst).origin).toEqual([1000, 2050]);
  });

  it("refuses a set that does not start top left, or has no matrices", () => {
    expect(() => gridOptions(tms({ tileMatrices: [{ ...matrix(0, 1, 1, 1), cornerOfOrigin: "bottomLeft" }] }))).toThrow(/top left/);
    expect(() => gridOptions(tms({ tileMatrices: [] }))).toThrow(/no matrices/);
  });
});

describe("tileUrl", () => {
  it("fills the template of TilesInfo.image", () => {
    expect(tileUrl("/api/terrains/3/v/0123456789abcdef/{layer}/{z}/{x}/{y}.{format}", "ortho", "jpg", 7, 12, 5))
      .toBe("/api/terrains/3/v/0123456789abcdef/ortho/7/12/5.jpg");
  });
});
