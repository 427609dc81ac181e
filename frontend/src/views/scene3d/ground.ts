// The 3D view's terrain: once the terrain's tiles exist, the chunked level of detail from its
// TileMatrixSet (chunks.ts); until then two meshes from the pyramid (terrain.ts) with the single
// overhead image. Either way the pyramid's coarsest level is loaded too: the ground under what is
// draped where nothing finer is.
import * as THREE from "three";
import type { Api, Heights, TerrainOut } from "../../api/client";
import { imageBlob, tileMatrixSet, type TilesInfo, tilesOf } from "../../api/heightTiles";
import { heightAt } from "../../state/heights";
import { drapeHeight } from "./changes";
import { ChunkedTerrain, gridOf, terrainCamera } from "./chunks";
import { resolution } from "./quadtree";
import { type Bounds, TerrainLod, thin } from "./terrain";

const COARSE_SIDE = 96; // cells on the larger side of the whole-terrain mesh
const PATCH_CELLS = 96; // cells on a side of the detailed patch near the camera

/** A disc the chunks refine first: the rover's footprint. */
export type Focus = { x: number; y: number; r: number }[];

export interface GroundEvents {
  changed(): void; // something new to draw
  coarseLoaded(): void; // what is draped can be draped now
  failed(): void; // the heights cannot be loaded
}

export class SceneGround {
  coarse: Heights | null = null;
  chunked: ChunkedTerrain | null = null;
  readonly tiles: TilesInfo | null;
  private lod: TerrainLod | null = null;
  private texture: THREE.Texture | null = null;
  private alive = true;
  /** The terrain has an ortho, so its vertices carry relief shades (relief.ts). */
  readonly shadable: boolean;
  private shading = true;
  private material: THREE.MeshBasicMaterial | null = null;

  constructor(api: Api, terrain: TerrainOut, private origin: THREE.Vector3, scene: THREE.Scene,
    private planHeights: () => Heights | null, on: GroundEvents) {
    const bounds = terrain.info.bounds as Bounds;
    const zr = (terrain.info as { z_range?: [number, number] }).z_range;
    const tiles = this.tiles = tilesOf(terrain);
    // No light per pixel (a software renderer cannot afford it): an ortho is shaded by its
    // vertices' colours (relief.ts), the hillshade synthesized from the DEM by itself.
    const lit = this.shadable = tiles ? tiles.layers.includes("ortho")
      : Boolean((terrain.params as { ortho?: unknown } | null)?.ortho);
    if (tiles) {
      void tileMatrixSet(tiles).then((tms) => {
        if (!this.alive) return;
        this.chunked = new ChunkedTerrain(tiles, gridOf(tiles, tms, bounds, zr ?? [0, 0]), origin, on.changed);
        this.chunked.setShading(this.shading);
        scene.add(this.chunked.group);
        on.changed();
      }, on.failed);
    } else {
      // Through api/'s imageBlob: the overhead view asks for the same image at the same moment, and it
      // is requested once for both.
      const texture = this.texture = new THREE.Texture();
      void imageBlob(api.imageUrl(terrain.id)).then((blob) => createImageBitmap(blob, { imageOrientation: "flipY" }))
        .then((bitmap) => {
          if (!this.alive) { bitmap.close(); return; }
          texture.image = bitmap;
          texture.flipY = false; // flipped while decoded: an ImageBitmap is never flipped on upload
          texture.needsUpdate = true;
          on.changed();
        }, on.failed);
      texture.colorSpace = THREE.NoColorSpace;
      texture.anisotropy = 1;
      texture.generateMipmaps = false; texture.minFilter = THREE.LinearFilter;
    }
    // The pyramid's coarsest level (at most 256 cells a side), thinned to COARSE_SIDE. Without
    // tiles it is also the whole-terrain mesh, and the plan's finest heights the patch near the camera.
    void api.heightsLevel(terrain.id).then((c) => {
      if (!this.alive) return;
      this.coarse = thin(c, COARSE_SIDE);
      if (!tiles) {
        const ground = this.material = new THREE.MeshBasicMaterial({ map: this.texture, vertexColors: lit && this.shading });
        this.lod = new TerrainLod(this.coarse, bounds, origin, ground, PATCH_CELLS, lit);
        const fine = planHeights();
        if (fine) this.lod.setFine(fine);
        scene.add(this.lod.group);
      }
      on.coarseLoaded();
    }, on.failed);
  }

  /** The ground what is draped lies on at (x, y): on the chunks, the drawn surface where it is above
   * the DEM (ChunkedTerrain.heightAt); with ``drawn`` false the DEM's alone (for the framing, which
   * must not move as chunks come and go). */
  heightAt(x: number, y: number, drawn = true): number | null {
    const coarse = this.coarse ? heightAt(this.coarse, x, y) : null;
    const chunked = this.chunked && (drawn ? this.chunked.heightAt(x, y) : this.chunked.demHeightAt(x, y));
    const fine = chunked ?? heightAt(this.planHeights(), x, y);
    return drapeHeight(this.tiles !== null, coarse, fine);
  }

  /** The plan's finer heights arrived: the patch near the camera uses them. */
  setFine(heights: Heights): void {
    this.lod?.setFine(heights);
  }

  /**
   * Let the detail follow the camera (and the rover's ``focus``, for the chunks); the stats for
   * the view's element (docs/webapp.md), or null when nothing changed that they show.
   */
  follow(camera: THREE.PerspectiveCamera, target: THREE.Vector3, viewportHeight: number, focus: Focus,
    rover: { x: number; y: number } | null): Record<string, string> | null {
    const c = this.chunked, o = this.origin;
    if (c) {
      c.update(terrainCamera(camera, o, viewportHeight), focus);
      const under = rover ? c.drawnAt(rover.x, rover.y) : null;
      // What the texture shows where the camera looks, beside what one screen pixel covers there.
      const at = c.drawnAt(target.x + o.x, target.y + o.y);
      const pixel = (2 * camera.position.distanceTo(target) * Math.tan(THREE.MathUtils.degToRad(camera.fov) / 2)) / viewportHeight;
      return { chunks: String(c.stats.chunks), terrainMeshes: String(c.stats.meshes),
        finestZoomUnderRover: under ? String(Math.min(under.z, c.grid.heightZoom)) : "",
        chunkZoomUnderRover: under ? String(under.z) : "",
        texelAtTarget: at ? String(resolution(c.grid, Math.min(at.z, c.grid.maxzoom))) : "",
        pixelAtTarget: pixel.toPrecision(4) };
    }
    if (this.lod?.update(target.x + o.x, target.y + o.y, camera.position.distanceTo(target))) {
      return { triangles: String(this.lod.triangles) };
    }
    return null;
  }

  /** The relief is shaded in the vertices (an ortho), not by the draped image alone. */
  get lit(): boolean {
    return this.shading && this.shadable;
  }

  /** Shade the relief, or show the draped image as it is (its radiometry untouched). */
  setShading(on: boolean): void {
    this.shading = on;
    this.chunked?.setShading(on);
    if (this.material) { this.material.vertexColors = this.shadable && on; this.material.needsUpdate = true; }
  }

  /** The terrain is drawn whole: every chunk wanted, or the overhead image loaded. */
  get drawn(): boolean {
    return this.chunked ? this.chunked.complete : Boolean(this.texture?.image);
  }

  dispose(): void {
    this.alive = false;
    this.texture?.dispose();
    this.material?.dispose();
    this.lod?.dispose();
    this.chunked?.dispose();
  }
}

/**
 * The world's origin (the terrain's centre at its lowest height) and the terrain's larger side:
 * the world is shifted so that GPU float32 keeps centimetres on projected coordinates of 10⁶ m.
 */
export function worldFrame(terrain: TerrainOut): { origin: THREE.Vector3; size: number } {
  const [x0, y0, x1, y1] = terrain.info.bounds as Bounds;
  const zr = (terrain.info as { z_range?: [number, number] }).z_range;
  return { origin: new THREE.Vector3((x0 + x1) / 2, (y0 + y1) / 2, zr ? zr[0] : 0), size: Math.max(x1 - x0, y1 - y0) };
}
