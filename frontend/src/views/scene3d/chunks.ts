// The chunked level-of-detail terrain (docs/tiles.md, docs/webapp.md "3D terrain"): the quadtree
// picks the chunks, this module loads their height and image tiles (nearest the rover and the
// camera first, a few at a time), keeps the recently used ones within a budget, and shows the
// chunks that cover the terrain now, coarser ones standing in until finer ones arrive.
import * as THREE from "three";
import { heightTile, imageTile, TileMatrixSet, TilesInfo } from "../../api/heightTiles";
import { chunkArrays, heightTileOf, imageTileOf, meshHeight, tileHeight } from "./chunkGeometry";
import { Camera, Chunk, chunkBounds, cover, key, loadOrder, matrixSize, Options, select, Selection, TileGrid } from "./quadtree";
import { greyColours } from "./relief";

// A software renderer (SwiftShader) pays per vertex and per draw: 16 quads a side (2 · 16² + 128
// skirt triangles) fit the screen-space error more tightly than 32 for fewer triangles in all
// (43 000 against 74 000 for the same view, 19 against 11 fps), and 8 needs too many draws
// (187 chunks, 12 fps).
export const QUADS = 16;
export const MAX_CHUNKS = 200; // drawn at once: 128 000 terrain triangles at most
const RESIDENT = 2 * MAX_CHUNKS; // meshes kept for when the camera comes back
const HEIGHT_TILES = 96; // height tiles kept (264 kB each)
const IN_FLIGHT = 6; // requests at once: the browser's connections to one host
const RETRIES = 3; // loads of a chunk before it is left out
// Pixels of projected vertex spacing before a chunk splits (Cesium's default error of 2 px is about
// 8 px of spacing). The texture carries the detail between vertices, the rover's ground is at DEM
// cells regardless, and a software renderer pays per draw: on the 4096² e2e DEM at mid-path,
// 16 px drew 37 chunks / 27 000 triangles at 28-29 fps, 12 px 43 / 31 000 at 17-24, 8 px
// 64 / 43 000 at 13-14 (SwiftShader, 512 × 450 canvas, this 2-core machine at load 5-6).
const THRESHOLD = 16;

/** The quadtree's grid from the TileMatrixSet, the terrain's bounds and its height range. */
export function gridOf(tiles: TilesInfo, tms: TileMatrixSet, bounds: [number, number, number, number],
  zRange: [number, number]): TileGrid {
  const m = tms.tileMatrices.find((t) => Number(t.id) === tiles.height_zoom) ?? tms.tileMatrices[0];
  const cellSize = m.cellSize * 2 ** (Number(m.id) - tiles.height_zoom);
  return {
    west: m.pointOfOrigin[0], north: m.pointOfOrigin[1], east: bounds[2], south: bounds[1],
    tileSize: tiles.tile_size, minzoom: tiles.minzoom, maxzoom: tiles.maxzoom, heightZoom: tiles.height_zoom,
    cellSize, zMin: zRange[0], zMax: zRange[1],
  };
}

const frustum = new THREE.Frustum(), viewProjection = new THREE.Matrix4();

/** The quadtree's camera: eye and frustum planes in terrain coordinates (the world is shifted by -origin). */
export function terrainCamera(camera: THREE.PerspectiveCamera, origin: THREE.Vector3, viewportHeight: number): Camera {
  camera.updateMatrixWorld();
  viewProjection.multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse);
  frustum.setFromProjectionMatrix(viewProjection);
  const planes = frustum.planes.map((p) => [p.normal.x, p.normal.y, p.normal.z,
    p.constant - p.normal.dot(origin)] as [number, number, number, number]);
  const eye = camera.position;
  return { eye: [eye.x + origin.x, eye.y + origin.y, eye.z + origin.z], fovY: THREE.MathUtils.degToRad(camera.fov),
    viewportHeight, planes };
}

interface Resident { mesh: THREE.Mesh; image: string; triangles: number }
interface Skin { texture: THREE.Texture; material: THREE.MeshBasicMaterial; users: number }

export class ChunkedTerrain {
  readonly group = new THREE.Group();
  private resident = new Map<string, Resident>(); // in order of last use (a Map keeps insertion order)
  private heights = new Map<string, Float32Array>(); // likewise
  private skins = new Map<string, Skin>(); // image tiles as textures, shared by the chunks they cover
  private loading = new Set<string>();
  // Tiles being fetched, so the chunks on one tile (the 256 finest chunks on a height_zoom tile, the
  // ones below maxzoom on an image tile) fetch it once.
  private fetching = new Map<string, Promise<unknown>>();
  private failed = new Map<string, { tries: number; until: number }>(); // retried a few times, later
  private selection: Selection | null = null;
  private drawn: Chunk[] = [];
  private merged = new Map<string, THREE.Mesh>(); // the drawn chunks of one image tile as one mesh, by their names
  private alive = true;
  readonly layer: string;
  /** Relief shading in the vertices (relief.ts): on an ortho, not on a hillshade, which has its own. */
  readonly lit: boolean;
  private shading = true; // the vertices' shades are drawn (the user can turn them off)
  /** Counts the height tiles at height_zoom loaded: what is draped on the ground follows them. */
  finestHeights = 0;
  private shows = 0; // the drawn set changed this many times
  private roots: string[] = [];

  /** ``changed`` is called when a chunk arrives (the view renders on demand). */
  constructor(private tiles: TilesInfo, readonly grid: TileGrid, private origin: THREE.Vector3,
    private changed: () => void) {
    this.layer = tiles.layers.includes("ortho") ? "ortho" : "hillshade";
    this.lit = this.layer === "ortho";
    this.group.name = "terrain chunks";
    const [w, h] = matrixSize(grid, grid.minzoom);
    for (let y = 0; y < h; y++) for (let x = 0; x < w; x++) this.roots.push(key({ z: grid.minzoom, x, y }));
  }

  /** Select for this camera and rover, start loads, show what covers the terrain; true if it changed. */
  update(cam: Camera, focus: Options["focus"]): boolean {
    this.selection = select(this.grid, cam, { quads: QUADS, threshold: THRESHOLD, maxChunks: MAX_CHUNKS, focus });
    this.pump();
    return this.show();
  }

  /** Every chunk the selection wants is drawn (nothing coarser stands in for a missing one; out of
   * sight, nothing needs to). */
  get complete(): boolean {
    const sel = this.selection;
    if (sel === null) return false;
    const shown = new Set(this.drawn.map(key));
    return sel.leaves.every((c) => { const k = key(c); return shown.has(k) || this.gaveUp(k) || sel.hidden.has(k); })
      && this.drawn.every((c) => !sel.internal.has(key(c)));
  }

  get stats(): { chunks: number; triangles: number; meshes: number } {
    let triangles = 0;
    for (const c of this.drawn) triangles += this.resident.get(key(c))?.triangles ?? 0;
    return { chunks: this.drawn.length, triangles, meshes: this.group.children.length };
  }

  /** The drawn chunk under terrain (x, y), if any. */
  drawnAt(x: number, y: number): Chunk | null {
    for (const c of this.drawn) {
      const [w, s, e, n] = chunkBounds(this.grid, c);
      if (x >= w && x < e && y > s && y <= n) return c;
    }
    return null;
  }

  /** The full-resolution height at (x, y) when its height tile at height_zoom is loaded. */
  demHeightAt(x: number, y: number): number | null {
    const g = this.grid, span = g.tileSize * g.cellSize;
    const t = { z: g.heightZoom, x: Math.floor((x - g.west) / span), y: Math.floor((g.north - y) / span) };
    const samples = this.heights.get(key(t));
    return samples ? tileHeight(g, t, samples, x, y) : null;
  }

  /**
   * Where what is draped lies at (x, y): the higher of the DEM's height and the drawn mesh's there
   * (meshHeight), so that the ribbon and the hazards stay on top of a coarser chunk that cuts across a
   * ridge or a step instead of vanishing into it; the DEM alone where no chunk of known heights is drawn.
   */
  heightAt(x: number, y: number): number | null {
    const dem = this.demHeightAt(x, y);
    const c = this.drawnAt(x, y);
    const samples = c && this.heights.get(key(heightTileOf(this.grid, c)));
    const mesh = c && samples ? meshHeight(this.grid, c, samples, QUADS, x, y) : null;
    return mesh === null ? dem : dem === null ? mesh : Math.max(dem, mesh);
  }

  /** Changes whenever what is draped should be draped again: finer heights, or other chunks drawn. */
  get drapeVersion(): number {
    return this.finestHeights + this.shows;
  }

  /** Draw the vertices' relief shading or the image alone (a shader change: no chunk is rebuilt). */
  setShading(on: boolean): void {
    this.shading = on;
    for (const s of this.skins.values()) { s.material.vertexColors = this.lit && on; s.material.needsUpdate = true; }
  }

  dispose(): void {
    this.alive = false;
    for (const r of this.resident.values()) r.mesh.geometry.dispose();
    for (const m of this.merged.values()) m.geometry.dispose();
    for (const s of this.skins.values()) drop(s);
    this.resident.clear(); this.skins.clear(); this.heights.clear();
  }

  /** Start the most urgent loads the selection still lacks, up to IN_FLIGHT at once. */
  private pump(): void {
    const sel = this.selection;
    if (!sel || !this.alive) return;
    const wanted = (k: string) => !this.resident.has(k) && !this.loading.has(k) && !this.waiting(k);
    // The minzoom chunks first, whatever the camera: they are the fallback for everything else; then
    // the route's chain of zooms down to its leaves (loadOrder).
    const roots = this.roots.filter(wanted);
    for (const k of [...roots, ...loadOrder(sel, wanted)]) {
      if (this.loading.size >= IN_FLIGHT) break;
      if (this.loading.has(k)) continue; // a root that is also a leaf
      void this.load(k);
    }
  }

  private async load(k: string): Promise<void> {
    this.loading.add(k);
    const [z, x, y] = k.split("/").map(Number);
    const c = { z, x, y };
    try {
      const [samples, image] = await Promise.all([this.heightsOf(heightTileOf(this.grid, c)), this.skin(imageTileOf(this.grid, c))]);
      if (!this.alive) return;
      const a = chunkArrays(this.grid, c, samples, QUADS, this.origin.z);
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute("position", new THREE.BufferAttribute(a.positions, 3));
      geometry.setAttribute("uv", new THREE.BufferAttribute(a.uvs, 2));
      if (this.lit) geometry.setAttribute("color", new THREE.BufferAttribute(greyColours(a.shades), 3));
      geometry.setIndex(new THREE.BufferAttribute(a.index, 1));
      geometry.computeBoundingSphere();
      const skin = this.skins.get(image)!;
      skin.users++;
      const mesh = new THREE.Mesh(geometry, skin.material);
      mesh.name = `chunk ${k}`;
      mesh.position.set(a.centre[0] - this.origin.x, a.centre[1] - this.origin.y, 0);
      mesh.updateMatrix();
      mesh.matrixAutoUpdate = false; // chunks never move
      this.resident.set(k, { mesh, image, triangles: a.triangles });
      this.failed.delete(k);
    } catch {
      const image = key(imageTileOf(this.grid, c)), skin = this.skins.get(image);
      if (skin && skin.users === 0) { drop(skin); this.skins.delete(image); } // no chunk took it up
      // Its parent keeps standing in for it; a failure may pass (a busy server), so try again later.
      const tries = (this.failed.get(k)?.tries ?? 0) + 1, delay = 1000 * 2 ** tries;
      this.failed.set(k, { tries, until: performance.now() + delay });
      if (tries < RETRIES) setTimeout(() => this.alive && this.changed(), delay + 10);
    } finally {
      this.loading.delete(k);
    }
    if (!this.alive) return;
    this.evict();
    this.pump();
    this.changed();
  }

  private gaveUp(k: string): boolean {
    return (this.failed.get(k)?.tries ?? 0) >= RETRIES;
  }

  /** Failed, and not to be tried again yet (or ever). */
  private waiting(k: string): boolean {
    const f = this.failed.get(k);
    return f !== undefined && (f.tries >= RETRIES || performance.now() < f.until);
  }

  /** Fetch once: the same promise for every caller while it runs. */
  private once<T>(k: string, run: () => Promise<T>): Promise<T> {
    let p = this.fetching.get(k) as Promise<T> | undefined;
    if (!p) {
      p = run().finally(() => this.fetching.delete(k));
      this.fetching.set(k, p);
    }
    return p;
  }

  private async heightsOf(t: Chunk): Promise<Float32Array> {
    const k = key(t);
    const have = this.heights.get(k);
    if (have) { this.heights.delete(k); this.heights.set(k, have); return have; }
    const samples = await this.once(`h ${k}`, () => heightTile(this.tiles, t.z, t.x, t.y));
    if (this.heights.has(k)) return samples; // another chunk on this tile stored it
    this.heights.set(k, samples);
    if (t.z === this.grid.heightZoom) this.finestHeights++;
    while (this.heights.size > HEIGHT_TILES) this.heights.delete(this.heights.keys().next().value!);
    return samples;
  }

  /** The texture of an image tile (loaded once, shared); resolves to its key in ``skins``. */
  private async skin(t: Chunk): Promise<string> {
    const k = key(t);
    if (this.skins.has(k)) return k;
    const bitmap = await this.once(`i ${k}`, () => imageTile(this.tiles, this.layer, t.z, t.x, t.y));
    if (this.skins.has(k)) return k; // another chunk on this tile made the texture
    const texture = new THREE.Texture(bitmap);
    texture.flipY = false; // an ImageBitmap is never flipped; the UVs count v from the north
    texture.colorSpace = THREE.NoColorSpace;
    // No mipmaps: the selection keeps texels near screen pixels, and a software renderer's
    // mipmap generation and sampling cost more than the little shimmer they save.
    texture.minFilter = THREE.LinearFilter;
    texture.generateMipmaps = false;
    texture.needsUpdate = true;
    // No light per pixel: an ortho is shaded by its vertices' colours, a hillshade by itself.
    const material = new THREE.MeshBasicMaterial({ map: texture, vertexColors: this.lit && this.shading });
    this.skins.set(k, { texture, material, users: 0 });
    return k;
  }

  /** Show the chunks that cover the terrain now; true when that set changed. */
  private show(): boolean {
    const sel = this.selection!;
    const next = cover(this.grid, sel, (k) => this.resident.has(k));
    const same = next.length === this.drawn.length && next.every((c, i) => key(c) === key(this.drawn[i]));
    for (const c of next) { // most recently used last
      const k = key(c), r = this.resident.get(k)!;
      this.resident.delete(k); this.resident.set(k, r);
    }
    if (same) return false;
    this.drawn = next;
    this.shows++;
    this.group.clear();
    // One mesh per image tile: the chunks draping the same texture (the finer ones below maxzoom,
    // on the rover's ground most of all) drawn in one call, since a software renderer pays per draw.
    const byImage = new Map<string, Resident[]>();
    for (const c of next) {
      const r = this.resident.get(key(c))!;
      const list = byImage.get(r.image);
      if (list) list.push(r); else byImage.set(r.image, [r]);
    }
    const merged = new Map<string, THREE.Mesh>();
    for (const list of byImage.values()) {
      if (list.length === 1) { this.group.add(list[0].mesh); continue; }
      const sig = list.map((r) => r.mesh.name).join(" ");
      const mesh = this.merged.get(sig) ?? mergeMeshes(list.map((r) => r.mesh));
      merged.set(sig, mesh);
      this.group.add(mesh);
    }
    for (const [sig, mesh] of this.merged) if (!merged.has(sig)) mesh.geometry.dispose();
    this.merged = merged;
    return true;
  }

  /** Free the least recently used chunks beyond the budget, never one drawn or wanted now. */
  private evict(): void {
    if (this.resident.size <= RESIDENT) return;
    const keep = new Set([...this.roots, ...this.drawn.map(key), ...(this.selection?.leaves.map(key) ?? []),
      ...(this.selection?.internal ?? [])]);
    for (const [k, r] of this.resident) {
      if (this.resident.size <= RESIDENT) break;
      if (keep.has(k)) continue;
      this.resident.delete(k);
      r.mesh.geometry.dispose();
      const skin = this.skins.get(r.image)!;
      if (--skin.users === 0) { drop(skin); this.skins.delete(r.image); }
    }
  }
}

/** Chunk meshes of one material as one mesh, placed at the first (vertices stay near it: float32 keeps millimetres). */
function mergeMeshes(meshes: THREE.Mesh[]): THREE.Mesh {
  const base = meshes[0].position;
  let vertices = 0, indices = 0;
  for (const m of meshes) { vertices += m.geometry.attributes.position.count; indices += m.geometry.index!.count; }
  const positions = new Float32Array(vertices * 3), uvs = new Float32Array(vertices * 2);
  const lit = meshes[0].geometry.attributes.color !== undefined;
  const colours = lit ? new Float32Array(vertices * 3) : null;
  const index = vertices > 65535 ? new Uint32Array(indices) : new Uint16Array(indices);
  let v = 0, i = 0;
  for (const m of meshes) {
    const g = m.geometry, p = g.attributes.position.array as Float32Array, n = g.attributes.position.count;
    const dx = m.position.x - base.x, dy = m.position.y - base.y, dz = m.position.z - base.z;
    for (let k = 0; k < n; k++) {
      positions[3 * (v + k)] = p[3 * k] + dx;
      positions[3 * (v + k) + 1] = p[3 * k + 1] + dy;
      positions[3 * (v + k) + 2] = p[3 * k + 2] + dz;
    }
    uvs.set(g.attributes.uv.array as Float32Array, 2 * v);
    colours?.set(g.attributes.color.array as Float32Array, 3 * v);
    const src = g.index!.array;
    for (let k = 0; k < src.length; k++) index[i + k] = src[k] + v;
    v += n; i += src.length;
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.BufferAttribute(positions, 3));
  geometry.setAttribute("uv", new THREE.BufferAttribute(uvs, 2));
  if (colours) geometry.setAttribute("color", new THREE.BufferAttribute(colours, 3));
  geometry.setIndex(new THREE.BufferAttribute(index, 1));
  geometry.computeBoundingSphere();
  const mesh = new THREE.Mesh(geometry, meshes[0].material);
  mesh.name = `chunks ${meshes.map((m) => m.name.slice(6)).join(" ")}`;
  mesh.position.copy(base);
  mesh.updateMatrix();
  mesh.matrixAutoUpdate = false;
  return mesh;
}

function drop(s: Skin): void {
  s.texture.dispose();
  s.material.dispose();
  (s.texture.image as ImageBitmap).close(); // uploaded already: the GPU keeps its own copy
}
