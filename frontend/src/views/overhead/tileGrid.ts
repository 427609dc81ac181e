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

/**
 * The format to ask tile (z, x, y) in: a tile reaching beyond the data's ``bounds`` (the matrices'
 * last column and row; at zoom 0 of a 8 × 16 km terrain, its whole east half) comes as PNG, which
 * carries the mask as alpha (docs/tiles.md), where JPEG would paint the outside black over the map.
 */
export function edgeFormat(g: GridOptions, bounds: [number, number, number, number], format: string,
  z: number, x: number, y: number): string {
  if (format !== "jpg" && format !== "jpeg") return format; // PNG and WebP carry the mask already
  const span = g.resolutions[z] * g.tileSize[0], spanY = g.resolutions[z] * g.tileSize[1];
  const east = g.origin[0] + (x + 1) * span, south = g.origin[1] - (y + 1) * spanY;
  const eps = 1e-6 * span;
  return east > bounds[2] + eps || south < bounds[1] - eps ? "png" : format;
}
