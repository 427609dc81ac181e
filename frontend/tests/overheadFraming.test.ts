import { describe, expect, it } from "vitest";
import type { TileMatrixSet } from "../src/api/client";
import { MARGIN, MIN_SIDE, routeFrame } from "../src/views/overhead/framing";
import { edgeFormat, gridOptions } from "../src/views/overhead/tileGrid";

// The mission-scale terrain of benchmarks/mission_data.py: 8 km east-west, 16 km north-south.
const MISSION: [number, number, number, number] = [1000000, -266384, 1008192, -250000];

describe("routeFrame: where the overhead view opens", () => {
  it("frames a 160 m route on a 16 km terrain at the route, not the terrain", () => {
    const cx = 1004096, cy = -258192;
    const waypoints = [0, 1, 2, 3, 4].map((i) => ({ x: cx - 80 + 40 * i, y: cy + (i % 2 ? 15 : -15) }));
    const [x0, y0, x1, y1] = routeFrame(waypoints, [], MISSION);
    // 160 m × 30 m grown by the margin on each side; the short side to MIN_SIDE.
    expect(x1 - x0).toBeCloseTo(160 * (1 + 2 * MARGIN), 6);
    expect(y1 - y0).toBeCloseTo(Math.max(MIN_SIDE, 30 * (1 + 2 * MARGIN)), 6);
    expect((x0 + x1) / 2).toBeCloseTo(cx, 6);
    expect((y0 + y1) / 2).toBeCloseTo(cy, 6);
  });

  it("takes in the hazards' discs, beside the route too", () => {
    const f = routeFrame([{ x: 0, y: 0 }, { x: 100, y: 0 }], [{ x: 50, y: 60, radius: 5 }], [-1e4, -1e4, 1e4, 1e4]);
    expect([f[0], f[2]]).toEqual([-MARGIN * 100, 100 + MARGIN * 100]);
    // y from 0 to 65 (the disc's north rim), grown by 12 % of 65 on each side
    expect(f[3]).toBeCloseTo(65 + MARGIN * 65, 6);
    expect(f[1]).toBeCloseTo(-MARGIN * 65, 6);
  });

  it("frames a single waypoint or hazard with its surroundings", () => {
    expect(routeFrame([{ x: 1004000, y: -258000 }], [], MISSION)).toEqual([1004000 - MIN_SIDE / 2, -258000 - MIN_SIDE / 2,
      1004000 + MIN_SIDE / 2, -258000 + MIN_SIDE / 2]);
  });

  it("is the whole terrain when the plan has no waypoint and no hazard, or a route over a good part of it", () => {
    expect(routeFrame([], [], MISSION)).toEqual(MISSION);
    const demo: [number, number, number, number] = [0, 0, 100, 100];
    expect(routeFrame([{ x: 0, y: 0 }, { x: 100, y: 100 }], [], demo)).toEqual(demo);
    // 15 m on the 100 m demo terrain: a 40 m frame, 40 % of the terrain's side
    expect(routeFrame([{ x: 10, y: 25 }, { x: 25, y: 25 }, { x: 25, y: 40 }], [], demo)).toEqual(demo);
  });
});

describe("edgeFormat: tiles reaching beyond the data", () => {
  // The mission terrain's matrices: zoom 0 one tile of 64 m pixels (16 384 m a side, so its east half
  // is beyond the 8 192 m terrain), zoom 1 one column of 32 m pixels (8 192 m: exactly the width).
  const m = (id: number, cellSize: number, w: number, h: number) => ({ id: String(id), cellSize, cornerOfOrigin: "topLeft",
    pointOfOrigin: [1000000, -250000] as [number, number], tileWidth: 256, tileHeight: 256, matrixWidth: w, matrixHeight: h });
  const g = gridOptions({ tileMatrices: [m(0, 64, 1, 1), m(1, 32, 1, 2), m(2, 16, 2, 4)] } as unknown as TileMatrixSet);

  it("asks a JPEG tile that reaches beyond the terrain as PNG (its outside transparent, not black)", () => {
    expect(edgeFormat(g, MISSION, "jpg", 0, 0, 0)).toBe("png");
  });

  it("keeps JPEG for the tiles inside, and PNG or WebP as they are", () => {
    expect(edgeFormat(g, MISSION, "jpg", 1, 0, 0)).toBe("jpg");
    expect(edgeFormat(g, MISSION, "jpg", 2, 1, 3)).toBe("jpg");
    expect(edgeFormat(g, MISSION, "webp", 0, 0, 0)).toBe("webp");
  });

  it("asks the last row as PNG where the terrain ends inside it", () => {
    const short: [number, number, number, number] = [1000000, -262000, 1008192, -250000]; // 12 km: row 2 of zoom 2 is cut
    expect(edgeFormat(g, short, "jpg", 2, 0, 2)).toBe("png");
    expect(edgeFormat(g, short, "jpg", 2, 0, 1)).toBe("jpg");
  });
});
