// The terrain as a mesh: one vertex per cell centre of a pyramid level, the overhead image draped
// over the terrain's bounds, triangles only where all corners have a height (nodata stays a hole).
import * as THREE from "three";
import type { Heights } from "../../api/client";

export { heightAt as heightBilinear } from "../../state/heights";

export type Bounds = [number, number, number, number];

export function terrainMesh(h: Heights, bounds: Bounds, origin: THREE.Vector3, material: THREE.Material): THREE.Mesh {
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
  const index: number[] = [];
  const valid = (k: number) => !Number.isNaN(h.z[k]);
  for (let r = 0; r + 1 < rows; r++) {
    for (let c = 0; c + 1 < cols; c++) {
      const a = r * cols + c, b = a + 1, d = a + cols, e = d + 1;
      if (valid(a) && valid(b) && valid(d) && valid(e)) index.push(a, d, b, b, d, e);
    }
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.BufferAttribute(positions, 3));
  geometry.setAttribute("uv", new THREE.BufferAttribute(uvs, 2));
  geometry.setIndex(rows * cols > 65535 ? new THREE.Uint32BufferAttribute(index, 1) : new THREE.Uint16BufferAttribute(index, 1));
  geometry.computeVertexNormals();
  geometry.computeBoundingSphere();
  const mesh = new THREE.Mesh(geometry, material);
  mesh.name = `terrain ${rows}x${cols}`;
  return mesh;
}

/** The pyramid level whose larger side has at most ``side`` cells. */
export function levelFor(shape: [number, number], side: number): number {
  let level = 0;
  while (Math.max(shape[0], shape[1]) / 2 ** level > side) level++;
  return level;
}
