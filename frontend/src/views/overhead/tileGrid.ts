// The overhead view's tile grid from a terrain's OGC TileMatrixSet (pure: tested alone). Every
// matrix of the terrain's set shares the DEM's top-left corner as origin (docs/tiles.md), so one
// origin, the resolutions by zoom and the tile size are all OpenLayers' TileGrid needs; tile (z, x, y)
// then counts x east and y south from that corner, as the tile URLs do.
import type { TileMatrixSet } from "../../api/client";

export interface GridOptions {
  origin: [number, number];
  resolutions: number[]; // metres per pixel by zoom, coarsest first
  tileSize: [number, number];
  sizes: [number, number][]; // tiles across and down at each zoom
}

// A CRS whose first axis is the northing lists the origin as (north, west): OpenLayers wants x first.
const northFirst = (axes?: string[]) => !!axes?.length && /^(y|n|lat|north)/i.test(axes[0]);

export function gridOptions(tms: TileMatrixSet): GridOptions {
  const matrices = [...tms.tileMatrices].sort((a, b) => Number(a.id) - Number(b.id));
  if (!matrices.length) throw new Error("the tile matrix set has no matrices");
  const first = matrices[0];
  const [a, b] = first.pointOfOrigin;
  if (first.cornerOfOrigin && first.cornerOfOrigin !== "topLeft") throw new Error("tile matrices must start top left");
  return {
    origin: northFirst(tms.orderedAxes ?? undefined) ? [b, a] : [a, b],
    resolutions: matrices.map((m) => m.cellSize),
    tileSize: [first.tileWidth, first.tileHeight],
    sizes: matrices.map((m) => [m.matrixWidth, m.matrixHeight]),
  };
}

/** A tile's URL from the `TilesInfo.image` template. */
export const tileUrl = (template: string, layer: string, format: string, z: number, x: number, y: number) =>
  template.replace("{layer}", layer).replace("{format}", format)
    .replace("{z}", String(z)).replace("{x}", String(x)).replace("{y}", String(y));
