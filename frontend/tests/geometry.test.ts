import { describe, expect, it } from "vitest";
import { insertAfter, moveTo, nearestSegment, type Point, pointNear } from "../src/state/geometry";

// An L-shaped path: east 10 m, then north 10 m.
//   (0,10)          (10,10) = C
//                      |
//   A = (0,0) ----- (10,0) = B
const L: Point[] = [{ x: 0, y: 0 }, { x: 10, y: 0 }, { x: 10, y: 10 }];

describe("nearestSegment", () => {
  it("is null with fewer than two points (no segment)", () => {
    expect(nearestSegment([], { x: 0, y: 0 })).toBeNull();
    expect(nearestSegment([{ x: 1, y: 1 }], { x: 0, y: 0 })).toBeNull();
  });

  it("drops a perpendicular onto the segment when the foot lies inside it", () => {
    // (4, 3) is 3 m north of AB; its foot is (4, 0). It is 6 m from BC, so AB wins.
    expect(nearestSegment(L, { x: 4, y: 3 })).toEqual({ index: 0, point: { x: 4, y: 0 }, distance: 3 });
    // (13, 6) is 3 m east of BC, foot (10, 6); the index is the segment's first waypoint (B = 1).
    expect(nearestSegment(L, { x: 13, y: 6 })).toEqual({ index: 1, point: { x: 10, y: 6 }, distance: 3 });
  });

  it("clamps the foot to the segment's ends", () => {
    // (-3, -4) is behind A: the nearest point of AB is A itself, 5 m away (3-4-5).
    expect(nearestSegment(L, { x: -3, y: -4 })).toEqual({ index: 0, point: { x: 0, y: 0 }, distance: 5 });
    // (10, 14) is beyond C: the nearest point is C, 4 m away.
    expect(nearestSegment(L, { x: 10, y: 14 })).toEqual({ index: 1, point: { x: 10, y: 10 }, distance: 4 });
  });

  it("handles a diagonal segment", () => {
    // Segment (0,0)-(4,4); from (0,4) the foot is the midpoint (2,2), at distance √8.
    const hit = nearestSegment([{ x: 0, y: 0 }, { x: 4, y: 4 }], { x: 0, y: 4 })!;
    expect(hit.index).toBe(0);
    expect(hit.point.x).toBeCloseTo(2, 12);
    expect(hit.point.y).toBeCloseTo(2, 12);
    expect(hit.distance).toBeCloseTo(Math.sqrt(8), 12);
  });

  it("keeps the first segment on a tie (both segments meet at the corner)", () => {
    // (12, -4) lies outside the corner B: both AB and BC are nearest at B, √20 away.
    const hit = nearestSegment(L, { x: 12, y: -4 })!;
    expect(hit).toEqual({ index: 0, point: { x: 10, y: 0 }, distance: Math.hypot(2, 4) });
  });

  it("survives a zero-length segment (two equal waypoints) without NaN", () => {
    const points = [{ x: 1, y: 1 }, { x: 1, y: 1 }, { x: 5, y: 1 }];
    // Far from the doubled point, the real segment wins.
    expect(nearestSegment(points, { x: 3, y: 2 })).toEqual({ index: 1, point: { x: 3, y: 1 }, distance: 1 });
    // Right next to it, the degenerate segment's "foot" is the point itself.
    expect(nearestSegment(points.slice(0, 2), { x: 4, y: 5 })).toEqual({ index: 0, point: { x: 1, y: 1 }, distance: 5 });
  });

  it("reports distance 0 for a point on the path", () => {
    expect(nearestSegment(L, { x: 10, y: 7.5 })).toEqual({ index: 1, point: { x: 10, y: 7.5 }, distance: 0 });
  });
});

describe("pointNear", () => {
  it("finds the waypoint within the radius", () => {
    expect(pointNear(L, { x: 10.3, y: 0.4 }, 0.6)).toBe(1); // 0.5 m away (3-4-5 scaled)
    expect(pointNear(L, { x: 0, y: 9 }, 0.5)).toBe(-1); // near no waypoint
  });

  it("includes the radius itself", () => {
    expect(pointNear(L, { x: 10, y: 10.5 }, 0.5)).toBe(2);
    expect(pointNear(L, { x: 10, y: 10.5 }, 0.499)).toBe(-1);
  });

  it("prefers the last waypoint when several are in reach (it is drawn on top)", () => {
    const points = [{ x: 0, y: 0 }, { x: 0.2, y: 0 }, { x: 5, y: 5 }];
    expect(pointNear(points, { x: 0.05, y: 0 }, 1)).toBe(1); // nearer to 0, but 1 lies on top
  });

  it("is -1 without waypoints", () => {
    expect(pointNear([], { x: 0, y: 0 }, 10)).toBe(-1);
  });
});

describe("insertAfter", () => {
  const P = { x: 5, y: 0 };

  it("inserts after the given index (the segment's first waypoint, from nearestSegment)", () => {
    expect(insertAfter(L, 0, P)).toEqual([L[0], P, L[1], L[2]]);
    expect(insertAfter(L, 1, P)).toEqual([L[0], L[1], P, L[2]]);
  });

  it("appends after the last waypoint and prepends with index -1", () => {
    expect(insertAfter(L, 2, P)).toEqual([...L, P]);
    expect(insertAfter(L, -1, P)).toEqual([P, ...L]);
  });

  it("returns a new array and leaves the input alone (edits are undoable commands)", () => {
    const before = structuredClone(L);
    const out = insertAfter(L, 0, P);
    expect(out).not.toBe(L);
    expect(L).toEqual(before);
  });

  it("puts a point found by nearestSegment between that segment's ends", () => {
    const hit = nearestSegment(L, { x: 13, y: 6 })!;
    expect(insertAfter(L, hit.index, hit.point)).toEqual([L[0], L[1], { x: 10, y: 6 }, L[2]]);
  });
});

describe("moveTo", () => {
  it("replaces only the waypoint at the index", () => {
    expect(moveTo(L, 1, { x: 11, y: -1 })).toEqual([L[0], { x: 11, y: -1 }, L[2]]);
  });

  it("returns a new array and leaves the input alone", () => {
    const before = structuredClone(L);
    const out = moveTo(L, 0, { x: 9, y: 9 });
    expect(out).not.toBe(L);
    expect(L).toEqual(before);
    expect(out[1]).toBe(L[1]); // untouched waypoints are shared, not copied
  });

  it("changes nothing for an index outside the path", () => {
    expect(moveTo(L, 7, { x: 9, y: 9 })).toEqual(L);
    expect(moveTo(L, -1, { x: 9, y: 9 })).toEqual(L);
  });
});
