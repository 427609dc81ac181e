import { describe, expect, it } from "vitest";
import type { Heights } from "../src/api/client";
import { heightAt, heightAtPoint, PointHeights } from "../src/state/heights";

// A 3 x 4 grid in the GDAL convention: origin (100, 50) is the outer (north-west) corner of the
// top-left cell, cells are 2 m wide (x) and 1 m tall (y), row 0 is the northern row and each value
// belongs to its cell's centre. Cell (row r, col c) is centred at x = 100 + 2c + 1, y = 50 - r - 0.5
// and holds 10r + c, except (2, 3), which is nodata. The grid covers x in [100, 108], y in [47, 50].
const ROWS = 3;
const COLS = 4;
function grid(): Heights {
  const z = new Float32Array(ROWS * COLS);
  for (let r = 0; r < ROWS; r++) for (let c = 0; c < COLS; c++) z[r * COLS + c] = 10 * r + c;
  z[2 * COLS + 3] = NaN;
  return { z, rows: ROWS, cols: COLS, cell: [2, 1], origin: [100, 50] };
}

describe("heightAt", () => {
  it("is null without heights", () => {
    expect(heightAt(null, 101, 49.5)).toBeNull();
  });

  it("returns each cell's value at its centre", () => {
    const h = grid();
    expect(heightAt(h, 101, 49.5)).toBe(0); // north-west cell
    expect(heightAt(h, 107, 49.5)).toBe(3); // north-east cell
    expect(heightAt(h, 101, 47.5)).toBe(20); // south-west cell
    expect(heightAt(h, 105, 48.5)).toBe(12); // row 1, col 2
    expect(heightAt(h, 103, 47.5)).toBe(21);
  });

  it("keeps row 0 in the north: y decreases with the row", () => {
    const h = grid();
    expect(heightAt(h, 103, 49.5)).toBe(1);
    expect(heightAt(h, 103, 48.5)).toBe(11);
    expect(heightAt(h, 103, 47.5)).toBe(21);
  });

  it("keeps the edge value between the outer edge and the first centre", () => {
    const h = grid();
    expect(heightAt(h, 100, 50)).toBe(0); // the origin corner itself is on the terrain
    expect(heightAt(h, 100.1, 49.9)).toBe(0);
    expect(heightAt(h, 107.9, 49.9)).toBe(3);
    expect(heightAt(h, 100.1, 47.1)).toBe(20);
  });

  it("is null outside the terrain", () => {
    const h = grid();
    expect(heightAt(h, 99.9, 49.5)).toBeNull(); // west
    expect(heightAt(h, 108.1, 49.5)).toBeNull(); // east
    expect(heightAt(h, 101, 50.1)).toBeNull(); // north
    expect(heightAt(h, 101, 46.9)).toBeNull(); // south
    expect(heightAt(h, 0, 0)).toBeNull();
    expect(heightAt(h, -101, -49.5)).toBeNull();
  });

  it("is null on nodata, and only there", () => {
    const h = grid();
    expect(heightAt(h, 107, 47.5)).toBeNull();
    expect(heightAt(h, 105, 47.5)).toBe(22);
    expect(heightAt(h, 107, 48.5)).toBe(13);
  });

  it("is null for a NaN position", () => {
    const h = grid();
    expect(heightAt(h, NaN, 49.5)).toBeNull();
    expect(heightAt(h, 101, NaN)).toBeNull();
  });

  // Bilinear between centres, as the backend's Terrain.height samples the DEM.
  it("interpolates bilinearly between centres", () => {
    const h = grid();
    expect(heightAt(h, 102, 49.5)).toBeCloseTo(0.5, 6); // halfway between cols 0 and 1 of row 0
    expect(heightAt(h, 101.9, 49.5)).toBeCloseTo(0.45, 6);
    expect(heightAt(h, 103, 49.0)).toBeCloseTo(6, 6); // halfway between rows 0 and 1 of col 1
    expect(heightAt(h, 102, 49.0)).toBeCloseTo((0 + 1 + 10 + 11) / 4, 6);
  });

  it("is null where a nodata cell contributes, but not on a valid centre beside it", () => {
    const h = grid();
    expect(heightAt(h, 106, 48)).toBeNull(); // between (1,2), (1,3), (2,2) and the nodata (2,3)
    expect(heightAt(h, 105, 48.5)).toBe(12);
  });
});

describe("PointHeights", () => {
  // A point query whose answers the test releases one by one.
  function controlled() {
    const asked: { x: number; y: number; answer: (z: number | null) => void; fail: (e: unknown) => void }[] = [];
    const query = (x: number, y: number) => new Promise<number | null>((answer, fail) => asked.push({ x, y, answer, fail }));
    return { asked, query };
  }
  const tick = () => new Promise((r) => setTimeout(r, 0));

  it("keeps one query in flight and asks for the newest position next, skipping the ones between", async () => {
    const { asked, query } = controlled();
    const shown: [number, number, number | null][] = [];
    const h = new PointHeights(query, () => -1, (x, y, z) => shown.push([x, y, z]));
    h.ask(1, 1);
    h.ask(2, 2);
    h.ask(3, 3);
    expect(asked.map((a) => a.x)).toEqual([1]);
    asked[0].answer(10); // about a position that is no longer the newest: not shown
    await tick();
    expect(shown).toEqual([]);
    expect(asked.map((a) => a.x)).toEqual([1, 3]);
    asked[1].answer(30);
    await tick();
    expect(shown).toEqual([[3, 3, 30]]);
  });

  it("answers from the fallback when a query fails, and stops asking a server without the query", async () => {
    const { asked, query } = controlled();
    const shown: (number | null)[] = [];
    const h = new PointHeights(query, (x) => x * 100, (_x, _y, z) => shown.push(z));
    h.ask(1, 0);
    asked[0].fail(new Error("network"));
    await tick();
    h.ask(2, 0);
    asked[1].fail(Object.assign(new Error("no such route"), { status: 404 }));
    await tick();
    h.ask(3, 0);
    await tick();
    expect(asked).toHaveLength(2);
    expect(shown).toEqual([100, 200, 300]);
  });

  it("shows nothing after dispose", async () => {
    const { asked, query } = controlled();
    const shown: unknown[] = [];
    const h = new PointHeights(query, () => 0, (...a) => shown.push(a));
    h.ask(1, 1);
    h.dispose();
    asked[0].answer(5);
    await tick();
    expect(shown).toEqual([]);
  });
});

describe("heightAtPoint", () => {
  it("is the point query's height, or the fallback's when the query fails", async () => {
    expect(await heightAtPoint(async () => 1.25, () => 9, 0, 0)).toBe(1.25);
    expect(await heightAtPoint(async () => null, () => 9, 0, 0)).toBeNull(); // off the terrain: no guess
    expect(await heightAtPoint(() => Promise.reject(new Error("down")), (x, y) => x + y, 2, 3)).toBe(5);
  });
});
