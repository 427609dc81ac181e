// The terrain imagery under the vector layers: the ortho (or the hillshade synthesized from the DEM)
// as 256² tiles of the terrain's own TileMatrixSet once the terrain is prepared (docs/tiles.md), or
// the single overhead image of at most 2048 pixels over the bounds while it has no tiles. The images
// come through api/ (imageBlob), which the 3D view shares, so a tile or image both views want is
// requested once; the TileMatrixSet JSON comes through api/ with the plan (the store's `tms`).
import type ImageWrapper from "ol/Image";
import type ImageTile from "ol/ImageTile";
import ImageLayer from "ol/layer/Image";
import type Layer from "ol/layer/Layer";
import TileLayer from "ol/layer/Tile";
import type Projection from "ol/proj/Projection";
import ImageStatic from "ol/source/ImageStatic";
import TileImage from "ol/source/TileImage";
import TileState from "ol/TileState";
import TileGrid from "ol/tilegrid/TileGrid";
import type { Api, TerrainOut, TileMatrixSet, TilesInfo } from "../../api/client";
import { imageBlob } from "../../api/heightTiles";
import { terrainBounds } from "./map";
import { edgeFormat, gridOptions, tileUrl } from "./tileGrid";

/** Metres per pixel of the finest imagery: the tiles' finest zoom, else the DEM's cell size. */
export function finestResolution(t: TerrainOut): number {
  const cell = Math.min(...(t.info.cell_size as number[]));
  const tiles = t.tiles;
  return tiles ? cell / 2 ** (tiles.maxzoom - tiles.height_zoom) : cell;
}

/** The single overhead image over the terrain's bounds (the fallback while there are no tiles). */
export function staticLayer(api: Api, t: TerrainOut, projection: Projection): ImageLayer<ImageStatic> {
  return new ImageLayer({
    source: new ImageStatic({ url: api.imageUrl(t.id), imageExtent: terrainBounds(t), projection,
      imageLoadFunction: (image, src) => fromBlob((image as ImageWrapper).getImage() as HTMLImageElement, src) }),
  });
}

/** The image tiles on the terrain's TileMatrixSet: the ortho where the terrain has one, else the hillshade. */
export function tiledLayer(t: TerrainOut, tiles: TilesInfo, tms: TileMatrixSet, projection: Projection): TileLayer<TileImage> {
  const grid = gridOptions(tms);
  const layer = tiles.layers.includes("ortho") ? "ortho" : "hillshade";
  const format = tiles.formats[layer] ?? "png";
  const source = new TileImage({
    projection,
    tileGrid: new TileGrid({ ...grid, extent: terrainBounds(t), minZoom: tiles.minzoom }),
    tileUrlFunction: (coord) => tileUrl(tiles.image, layer, edgeFormat(grid, terrainBounds(t), format, coord[0], coord[1], coord[2]),
      coord[0], coord[1], coord[2]),
    // Through api/, so a tile the 3D view asks for too is requested once (imageBlob).
    tileLoadFunction: (tile, src) => fromBlob((tile as ImageTile).getImage() as HTMLImageElement, src,
      () => tile.setState(TileState.ERROR)),
    transition: 0, // tiles appear whole: a half-faded tile is neither what was there nor what is
  });
  // Below the finest zoom OpenLayers magnifies the finest tiles (overzoom) rather than asking for more.
  return new TileLayer({ source, preload: 1 });
}

/** The imagery from the first frame: the tiles on the TileMatrixSet that came with the plan, else
 * (no tiles yet, no tile matrix set, or one OpenLayers cannot use) the single image. */
export function baseLayer(api: Api, t: TerrainOut, tms: TileMatrixSet | null, projection: Projection): Layer {
  try {
    if (t.tiles && tms) return tiledLayer(t, t.tiles, tms, projection);
  } catch {
    // fall through to the single image
  }
  return staticLayer(api, t, projection);
}

/** Show the image at ``src`` in ``img``, fetched through api/ (one request for every view that wants it). */
function fromBlob(img: HTMLImageElement, src: string, failed: () => void = () => img.dispatchEvent(new Event("error"))): void {
  imageBlob(src).then((blob) => {
    const url = URL.createObjectURL(blob);
    img.addEventListener("load", () => URL.revokeObjectURL(url), { once: true });
    img.src = url;
  }, failed);
}
