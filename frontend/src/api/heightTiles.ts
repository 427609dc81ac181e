// Tiles of a prepared terrain (docs/tiles.md): its TileMatrixSet, height tiles (258² float32 with a
// one-pixel border) and image tiles. The 3D terrain loads hundreds of these, so every request can be
// aborted when the camera has moved on; tile answers are immutable, so the browser caches them.
import { ApiError, oneTileMatrixSet, type TerrainOut, type TileMatrixSet, type TilesInfo } from "./client";

export type { TileMatrix, TileMatrixSet, TilesInfo } from "./client";

/** The terrain's tiles, once it is ready (null while it is prepared, or when it failed). */
export function tilesOf(terrain: TerrainOut): TilesInfo | null {
  return terrain.tiles ?? null;
}

export function tileUrl(template: string, z: number, x: number, y: number, layer = "", format = ""): string {
  return template.replace("{z}", String(z)).replace("{x}", String(x)).replace("{y}", String(y))
    .replace("{layer}", layer).replace("{format}", format);
}

async function get(url: string, signal?: AbortSignal): Promise<Response> {
  const response = await fetch(url, { credentials: "same-origin", signal });
  if (!response.ok) {
    const data = await response.json().catch(() => null);
    const e = data?.error ?? {};
    throw new ApiError(response.status, e.code ?? "http_error", e.message ?? response.statusText);
  }
  return response;
}

/** The terrain's TileMatrixSet: one request per URL, shared with `Api.tileMatrixSet`. */
export function tileMatrixSet(tiles: TilesInfo): Promise<TileMatrixSet> {
  return oneTileMatrixSet(tiles.tms, async () => (await get(tiles.tms)).json() as Promise<TileMatrixSet>);
}

/** A height tile: (tile_size + 2)² little-endian float32 samples, row 0 north, NaN = nodata. */
export async function heightTile(tiles: TilesInfo, z: number, x: number, y: number, signal?: AbortSignal): Promise<Float32Array> {
  const response = await get(tileUrl(tiles.heights, z, x, y), signal);
  const buffer = await response.arrayBuffer();
  const n = tiles.tile_size + 2;
  if (buffer.byteLength !== n * n * 4) throw new ApiError(500, "bad_tile", `height tile of ${buffer.byteLength} bytes`);
  // Little-endian on the wire; every browser's typed arrays are little-endian in practice.
  return new Float32Array(buffer);
}

// Image tiles by URL, as the overhead and the 3D view both ask for them: one request each, whoever
// asks first; the last RECENT stay, since both views want the same coarse tiles as a plan opens.
const RECENT = 64;
const imageBlobs = new Map<string, Promise<Blob>>();

/** The image tile at ``url`` as a Blob: one request for every view that asks for it at about the same time. */
export function imageBlob(url: string): Promise<Blob> {
  let blob = imageBlobs.get(url);
  if (blob) {
    imageBlobs.delete(url); // the most recently used last
    imageBlobs.set(url, blob);
    return blob;
  }
  blob = get(url).then((r) => r.blob());
  blob.catch(() => imageBlobs.delete(url)); // a failed tile is asked for again next time
  imageBlobs.set(url, blob);
  while (imageBlobs.size > RECENT) imageBlobs.delete(imageBlobs.keys().next().value!);
  return blob;
}

/** The URL of an image tile of ``layer``. */
export function imageTileUrl(tiles: TilesInfo, layer: string, z: number, x: number, y: number): string {
  return tileUrl(tiles.image, z, x, y, layer, tiles.formats[layer] ?? "png");
}

/** An image tile, decoded off the main thread, ready for a WebGL texture (not flipped). */
export async function imageTile(tiles: TilesInfo, layer: string, z: number, x: number, y: number): Promise<ImageBitmap> {
  const blob = await imageBlob(imageTileUrl(tiles, layer, z, x, y));
  return createImageBitmap(blob, { imageOrientation: "none", premultiplyAlpha: "none" });
}
