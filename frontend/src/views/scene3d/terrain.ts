// The terrain as meshes: one vertex per cell centre of a height grid, the overhead image draped
// over the terrain's bounds, triangles only where all corners have a height (nodata stays a hole).
import * as THREE from "three";
import type { Heights } from "../../api/client";
import { greyColours, gridShades } from "./relief";

export type Bounds = [number, number, number, number];
type CellFilter = (row: number, col: number) => boolean;

/** ``lit``: relief shading in vertex colours (relief.ts), for a material with ``vertexColors``. */
export function terrainMesh(h: Heights, bounds: Bounds, origin: THREE.Vector3, material: THREE.Material,
  lit = false): THREE.Mesh {
  const { rows, cols } = h;
  const positions = new Float32Array(rows * cols * 3);
  const uvs = new Float32Array(rows * cols * 2);
  const [x0, y0, x1, y1] = bounds;
  for (let r = 0; r < rows; r++) {
    const y = h.origin[1] - (r + 0.5) * h.cell[1];
    for (let c = 0; c < cols; c++) {
      const k = r * cols + c;
      const x = h.origin[0] + (c + 0.5) * h.cell[0];
      const z = h.z[k];
      positions[3 * k] = x - origin.x;
      positions[3 * k + 1] = y - origin.y;
      positions[3 * k + 2] = Number.isNaN(z) ? 0 : z - origin.z;
      uvs[2 * k] = (x - x0) / (x1 - x0);
      uvs[2 * k + 1] = (y - y0) / (y1 - y0); // the image's top row is north, v = 1 with flipY
    }
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.BufferAttribute(positions, 3));
  geometry.setAttribute("uv", new THREE.BufferAttribute(uvs, 2));
  if (lit) {
    const shades = gridShades(h.z, { width: cols, height: rows, row0: 0, col0: 0, step: 1, rows, cols,
      dx: h.cell[0], dy: h.cell[1] });
    geometry.setAttribute("color", new THREE.BufferAttribute(greyColours(shades), 3));
  }
  setCells(geometry, h, () => true);
  geometry.computeBoundingSphere();
  const mesh = new THREE.Mesh(geometry, material);
  mesh.name = `terrain ${rows}x${cols}`;
  return mesh;
}

/** Triangulate the cells ``keep`` accepts whose four corners have heights. */
function setCells(geometry: THREE.BufferGeometry, h: Heights, keep: CellFilter): void {
  const { rows, cols } = h;
  const index: number[] = [];
  const valid = (k: number) => !Number.isNaN(h.z[k]);
  for (let r = 0; r + 1 < rows; r++) {
    for (let c = 0; c + 1 < cols; c++) {
      const a = r * cols + c, b = a + 1, d = a + cols, e = d + 1;
      if (keep(r, c) && valid(a) && valid(b) && valid(d) && valid(e)) index.push(a, d, b, b, d, e);
    }
  }
  geometry.setIndex(rows * cols > 65535 ? new THREE.Uint32BufferAttribute(index, 1) : new THREE.Uint16BufferAttribute(index, 1));
}

/** ``side`` × ``side`` cells of ``h`` centred on world (x, y), clipped to the grid. */
export function crop(h: Heights, x: number, y: number, side: number): Heights {
  const c0 = Math.max(0, Math.min(h.cols - side, Math.round((x - h.origin[0]) / h.cell[0] - side / 2)));
  const r0 = Math.max(0, Math.min(h.rows - side, Math.round((h.origin[1] - y) / h.cell[1] - side / 2)));
  const rows = Math.min(side, h.rows), cols = Math.min(side, h.cols);
  const z = new Float32Array(rows * cols);
  for (let r = 0; r < rows; r++) z.set(h.z.subarray((r0 + r) * h.cols + c0, (r0 + r) * h.cols + c0 + cols), r * cols);
  return { z, rows, cols, cell: h.cell, origin: [h.origin[0] + c0 * h.cell[0], h.origin[1] - r0 * h.cell[1]] };
}

/**
 * Two levels of detail: a coarse mesh of the whole terrain, and — once the camera comes close — a
 * patch of the finest heights around the point it looks at, cut out of the coarse mesh. A software
 * renderer's cost follows the triangle count, so the detail is spent only where it can be seen.
 */
export class TerrainLod {
  readonly group = new THREE.Group();
  private coarseMesh: THREE.Mesh;
  private patch: { mesh: THREE.Mesh; grid: Heights; centre: [number, number] } | null = null;
  private fine: Heights | null = null;

  constructor(private coarse: Heights, private bounds: Bounds, private origin: THREE.Vector3,
    private material: THREE.Material, private patchCells = 160, private lit = false) {
    this.coarseMesh = terrainMesh(coarse, bounds, origin, material, lit);
    this.group.add(this.coarseMesh);
  }

  setFine(fine: Heights): void {
    if (fine.cell[0] < this.coarse.cell[0]) this.fine = fine;
  }

  /** Follow the camera; true when the meshes changed. ``target`` and ``distance`` in world metres. */
  update(targetX: number, targetY: number, distance: number): boolean {
    const fine = this.fine;
    const span = fine ? this.patchCells * fine.cell[0] : 0;
    const wanted = fine !== null && distance < span * 1.5;
    if (!wanted) return this.dropPatch();
    const p = this.patch;
    if (p && Math.hypot(targetX - p.centre[0], targetY - p.centre[1]) < span / 4) return false;
    this.dropPatch();
    const grid = crop(fine, targetX, targetY, this.patchCells);
    const mesh = terrainMesh(grid, this.bounds, this.origin, this.material, this.lit);
    mesh.renderOrder = 1;
    this.group.add(mesh);
    this.patch = { mesh, grid, centre: [targetX, targetY] };
    // Cut out of the coarse mesh the quads (between its cell centres) that lie inside the patch;
    // the quads on the patch's border stay, overlapping it, so no crack shows between the two.
    const c = this.coarse;
    const px0 = grid.origin[0], py1 = grid.origin[1];
    const px1 = px0 + grid.cols * grid.cell[0], py0 = py1 - grid.rows * grid.cell[1];
    setCells(this.coarseMesh.geometry, c, (r, col) => {
      const qx0 = c.origin[0] + (col + 0.5) * c.cell[0], qy1 = c.origin[1] - (r + 0.5) * c.cell[1];
      const inside = qx0 >= px0 && qx0 + c.cell[0] <= px1 && qy1 - c.cell[1] >= py0 && qy1 <= py1;
      return !inside;
    });
    return true;
  }

  /** Triangles drawn now (for the benchmark's context). */
  get triangles(): number {
    const count = (m: THREE.Mesh) => (m.geometry.index?.count ?? 0) / 3;
    return count(this.coarseMesh) + (this.patch ? count(this.patch.mesh) : 0);
  }

  dispose(): void {
    this.dropPatch();
    this.coarseMesh.geometry.dispose();
  }

  private dropPatch(): boolean {
    if (!this.patch) return false;
    this.group.remove(this.patch.mesh);
    this.patch.mesh.geometry.dispose();
    this.patch = null;
    setCells(this.coarseMesh.geometry, this.coarse, () => true);
    return true;
  }
}

/** Every k-th cell of ``h`` so that its larger side has at most ``side`` cells. */
export function thin(h: Heights, side: number): Heights {
  const k = Math.ceil(Math.max(h.rows, h.cols) / side);
  if (k <= 1) return h;
  const rows = Math.floor(h.rows / k), cols = Math.floor(h.cols / k);
  const z = new Float32Array(rows * cols);
  const o = Math.floor(k / 2); // the middle cell of each k × k block
  for (let r = 0; r < rows; r++) for (let c = 0; c < cols; c++) z[r * cols + c] = h.z[(r * k + o) * h.cols + c * k + o];
  // Shift the origin so each thinned centre sits on the centre of the cell it was taken from.
  const shift = o + 0.5 - k / 2;
  return { z, rows, cols, cell: [h.cell[0] * k, h.cell[1] * k],
    origin: [h.origin[0] + shift * h.cell[0], h.origin[1] - shift * h.cell[1]] };
}
