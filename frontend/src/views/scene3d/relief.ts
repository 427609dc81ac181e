// Relief shading baked into the terrain's vertices (docs/webapp.md "3D terrain"). An ortho draped
// on an unlit mesh looks flat: its own shading is the sun of the day it was taken, and at the
// 3D view's oblique angle the mesh's slopes barely show. A lit material would pay for the light per
// pixel, which a software renderer (SwiftShader) cannot afford at 30 fps; a brightness per vertex,
// from the same heights the vertices come from, costs one multiply per pixel in
// MeshBasicMaterial's vertex colours. Pure TypeScript, so Vitest checks the arithmetic.

// The sun of the hillshade the server synthesizes (terrain/overhead.py): from the north-west,
// the cartographic convention under which relief is not seen inverted.
export const SUN_AZIMUTH_DEG = 315;
export const SUN_ALTITUDE_DEG = 35;
const AMBIENT = 0.45; // brightness of a slope turned away from the sun: dark, never black
const BRIGHTEST = 1.35; // a slope facing the sun; flat ground is 1, the image as it is

const az = (SUN_AZIMUTH_DEG * Math.PI) / 180, alt = (SUN_ALTITUDE_DEG * Math.PI) / 180;
const SUN = [Math.sin(az) * Math.cos(alt), Math.cos(az) * Math.cos(alt), Math.sin(alt)];

/**
 * Brightness of ground with gradient (dz/dx east, dz/dy north): Lambert's cosine, scaled so that
 * flat ground is 1, between AMBIENT (turned away) and BRIGHTEST (facing the sun).
 *
 * @example shadeOfGradient(0, 0) // 1
 */
export function shadeOfGradient(p: number, q: number): number {
  const cos = (-p * SUN[0] - q * SUN[1] + SUN[2]) / Math.sqrt(1 + p * p + q * q);
  return Math.min(BRIGHTEST, AMBIENT + ((1 - AMBIENT) * Math.max(0, cos)) / SUN[2]);
}

/** A vertex grid sampled from a height raster: every ``step``-th cell from (row0, col0). */
export interface Sampling {
  width: number; height: number; // of the raster, row-major, row 0 north, NaN = nodata
  row0: number; col0: number; step: number;
  rows: number; cols: number; // vertices
  dx: number; dy: number; // metres per raster cell
}

/**
 * The brightness of each vertex of ``s`` (row-major), from the slope between its neighbours at
 * the vertex spacing: the relief the mesh itself has. Near the raster's edge or nodata the
 * difference is one-sided; a vertex without heights around it is flat (1).
 */
export function gridShades(z: ArrayLike<number>, s: Sampling): Float32Array {
  const out = new Float32Array(s.rows * s.cols);
  const at = (r: number, c: number) => z[r * s.width + c];
  for (let j = 0; j < s.rows; j++) {
    const r = s.row0 + j * s.step;
    const rn = Math.max(0, r - s.step), rs = Math.min(s.height - 1, r + s.step);
    for (let i = 0; i < s.cols; i++) {
      const c = s.col0 + i * s.step, zc = at(r, c);
      if (Number.isNaN(zc)) { out[j * s.cols + i] = 1; continue; }
      const cw = Math.max(0, c - s.step), ce = Math.min(s.width - 1, c + s.step);
      const p = slope(at(r, cw), cw, at(r, ce), ce, zc, c) / s.dx;
      const q = slope(at(rs, c), -rs, at(rn, c), -rn, zc, -r) / s.dy; // north is up: rows count down
      out[j * s.cols + i] = shadeOfGradient(p, q);
    }
  }
  return out;
}

/** dz per cell between (za at a) and (zb at b), either replaced by the centre when it is nodata. */
function slope(za: number, a: number, zb: number, b: number, zc: number, c: number): number {
  if (Number.isNaN(za)) { za = zc; a = c; }
  if (Number.isNaN(zb)) { zb = zc; b = c; }
  return b === a ? 0 : (zb - za) / (b - a);
}

/** Grey RGB vertex colours from brightnesses (MeshBasicMaterial multiplies its map by them). */
export function greyColours(shades: ArrayLike<number>, into?: Float32Array): Float32Array {
  const out = into ?? new Float32Array(shades.length * 3);
  for (let k = 0; k < shades.length; k++) out[3 * k] = out[3 * k + 1] = out[3 * k + 2] = shades[k];
  return out;
}
