import { describe, expect, it } from "vitest";
import type { Simulation } from "../src/api/client";
import { pathSpans, turnClasses } from "../src/views/overhead/spans";

// A straight 10 m path east along y = 5, sampled every 2 m, safe up to 3 m, then collision to 7 m,
// then risky: the colours change at 3 m and 7 m, between samples.
function simulation(): Simulation {
  const s = [0, 2, 4, 6, 8, 10];
  return {
    revision: 1, violations: [], hazards: [], summary: null,
    samples: { s, x: s.map((v) => 100 + v), y: s.map(() => 5) },
    segments: [{ start_s: 0, end_s: 3, class: "safe" }, { start_s: 3, end_s: 7, class: "collision" },
      { start_s: 7, end_s: 10, class: "risky" }],
    turns: [{ waypoint: 1, s: 4, x: 104, y: 5, from_heading_deg: 90, to_heading_deg: 0, angle_deg: 90, margin_m: 0.1,
      class: "risky", nearest_hazard: 0, flags: [] },
    { waypoint: 2, s: 8, x: 108, y: 5, from_heading_deg: 0, to_heading_deg: 90, angle_deg: 90, margin_m: 3,
      class: "safe", nearest_hazard: 0, flags: [] }],
  } as unknown as Simulation; // only the fields the spans read
}

describe("pathSpans", () => {
  it("cuts the samples at each span's exact start and end", () => {
    const spans = pathSpans(simulation());
    expect(spans.map((s) => s.class)).toEqual(["safe", "collision", "risky"]);
    expect(spans[0].coordinates).toEqual([[100, 5], [102, 5], [103, 5]]);
    expect(spans[1].coordinates).toEqual([[103, 5], [104, 5], [106, 5], [107, 5]]);
    expect(spans[2].coordinates).toEqual([[107, 5], [108, 5], [110, 5]]);
  });

  it("is empty before there is a simulation with samples", () => {
    expect(pathSpans(null)).toEqual([]);
    expect(pathSpans({ ...simulation(), samples: null })).toEqual([]);
    expect(pathSpans({ ...simulation(), segments: [] })).toEqual([]);
  });
});

describe("turnClasses", () => {
  it("names the waypoints whose turn in place is not safe", () => {
    expect([...turnClasses(simulation())]).toEqual([[1, "risky"]]);
    expect(turnClasses(null).size).toBe(0);
  });
});
