import { describe, expect, it } from "vitest";
import { chunkArrays, SAMPLES } from "../src/views/scene3d/chunkGeometry";
import { TileGrid } from "../src/views/scene3d/quadtree";
import { greyColours, gridShades, shadeOfGradient, SUN_ALTITUDE_DEG, SUN_AZIMUTH_DEG } from "../src/views/scene3d/relief";

const rad = Math.PI / 180;
const sun = [Math.sin(SUN_AZIMUTH_DEG * rad) * Math.cos(SUN_ALTITUDE_DEG * rad),
  Math.cos(SUN_AZIMUTH_DEG * rad) * Math.cos(SUN_ALTITUDE_DEG * rad), Math.sin(SUN_ALTITUDE_DEG * rad)];

/** Lambert's cosine between the sun and the upward normal of a plane tilted ``tilt`` degrees, facing ``facing`` (compass). */
function cosine(tilt: number, facing: number): number {
  const n = [Math.sin(tilt * rad) * Math.sin(facing * rad), Math.sin(tilt * rad) * Math.cos(facing * rad), Math.cos(tilt * rad)];
  return n[0] * sun[0] + n[1] * sun[1] + n[2] * sun[2];
}

/** A raster of ``rows`` × ``cols`` cells of ``cell`` metres holding the plane z = a·x + b·y (x east, y north). */
function plane(rows: number, cols: number, cell: number, a: number, b: number): Float32Array {
  const z = new Float32Array(rows * cols);
  for (let r = 0; r < rows; r++) for (let c = 0; c < cols; c++) z[r * cols + c] = a * c * cell + b * -r * cell;
  return z;
}

describe("relief shading", () => {
  it("leaves flat ground as the image is, and follows Lambert's cosine on slopes", () => {
    expect(shadeOfGradient(0, 0)).toBeCloseTo(1, 6);
    // A 20° slope facing south-west: neither towards the sun (north-west) nor away from it.
    const t = Math.tan(20 * rad), facing = 225;
    const p = -t * Math.sin(facing * rad), q = -t * Math.cos(facing * rad); // facing = downhill
    const expected = 0.45 + (0.55 * cosine(20, facing)) / sun[2];
    expect(shadeOfGradient(p, q)).toBeCloseTo(expected, 5);
  });

  it("brightens slopes facing the north-west sun and darkens those turned away, within bounds", () => {
    const towards = shadeOfGradient(0.5, -0.5); // rising to the south-east: faces north-west
    const away = shadeOfGradient(-0.5, 0.5);
    expect(towards).toBeGreaterThan(1.2);
    expect(away).toBeLessThan(0.8);
    expect(shadeOfGradient(100, -100)).toBeLessThanOrEqual(1.35);
    expect(shadeOfGradient(-100, 100)).toBeCloseTo(0.45, 6); // past the terminator: the ambient floor
  });

  it("reads north as up in a raster whose rows count southwards", () => {
    // Heights rise to the north (b > 0): the slope faces south, away from a north-west sun.
    const s = { width: 6, height: 5, row0: 0, col0: 0, step: 1, rows: 5, cols: 6, dx: 2, dy: 2 };
    const shades = gridShades(plane(5, 6, 2, 0, 0.3), s);
    for (const v of shades) expect(v).toBeCloseTo(shadeOfGradient(0, 0.3), 5);
    const east = gridShades(plane(5, 6, 2, 0.3, 0), s); // rising to the east: faces west
    for (const v of east) expect(v).toBeCloseTo(shadeOfGradient(0.3, 0), 5);
    expect(east[0]).toBeGreaterThan(1);
  });

  it("takes the slope at the vertex spacing, one-sided at edges and beside nodata", () => {
    const z = plane(9, 9, 1, 0.2, -0.1);
    z[4 * 9 + 6] = NaN; // vertex (2, 3) at step 2: the middle vertex's east neighbour
    const shades = gridShades(z, { width: 9, height: 9, row0: 0, col0: 0, step: 2, rows: 5, cols: 5, dx: 1, dy: 1 });
    expect(shades[2 * 5 + 3]).toBe(1); // no height: drawn as flat (its quads are not drawn anyway)
    // (2, 4) is on the east edge, its west neighbour the hole: no east-west slope to be had.
    expect(shades[2 * 5 + 4]).toBeCloseTo(shadeOfGradient(0, -0.1), 5);
    shades.forEach((v, k) => k !== 13 && k !== 14 && expect(v).toBeCloseTo(shadeOfGradient(0.2, -0.1), 5));
    const hole = plane(3, 4, 1, 0.2, 0);
    hole[5] = NaN; // (1, 1)
    const one = gridShades(hole, { width: 4, height: 3, row0: 0, col0: 0, step: 1, rows: 3, cols: 4, dx: 1, dy: 1 });
    expect(one[6]).toBeCloseTo(shadeOfGradient(0.2, 0), 5); // its west neighbour is nodata: one-sided
    expect(one[5]).toBe(1);
  });

  it("gives each chunk vertex, skirts included, the shade of its part of the height tile", () => {
    const g: TileGrid = { west: 0, north: 256, east: 256, south: 0, tileSize: 256, minzoom: 0, maxzoom: 0,
      heightZoom: 0, cellSize: 1, zMin: 0, zMax: 100 };
    const samples = new Float32Array(SAMPLES * SAMPLES);
    for (let r = 0; r < SAMPLES; r++) for (let c = 0; c < SAMPLES; c++) samples[r * SAMPLES + c] = 0.25 * c;
    const a = chunkArrays(g, { z: 0, x: 0, y: 0 }, samples, 16, 0);
    expect(a.shades.length).toBe(a.positions.length / 3);
    for (const v of a.shades) expect(v).toBeCloseTo(shadeOfGradient(0.25, 0), 5);
    expect(Array.from(greyColours([0.5, 2]))).toEqual([0.5, 0.5, 0.5, 2, 2, 2]);
  });
});
