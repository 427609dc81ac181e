import { describe as suite, expect, it } from "vitest";
import { describe, titleOf } from "../src/state/conflictText";

suite("the conflict dialog's words", () => {
  it("names each kind of object in good English", () => {
    expect(titleOf({ what: "hazard", changedBy: "cora" })).toBe("cora changed this hazard while you edited it");
    expect(titleOf({ what: "waypoints", changedBy: "cora" })).toBe("cora changed the waypoints while you edited it");
    expect(titleOf({ what: "settings", changedBy: null })).toBe("Someone changed the settings while you edited it");
    expect(titleOf({ what: "plan", changedBy: "dan" })).toBe("dan changed the plan's name and rover while you edited it");
  });

  it("describes a deleted hazard and a route", () => {
    expect(describe("hazard", null)).toEqual(["deleted"]);
    expect(describe("waypoints", { waypoints: [{ x: 1, y: 2 }] })).toEqual(["1 waypoint", "1: 1.0, 2.0"]);
  });
});
