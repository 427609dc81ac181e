import { describe, expect, it } from "vitest";
import { solverText } from "../src/panels/pose";

describe("the Pose readout's solver", () => {
  it("names the plan's solver, and a drag's small-angle preview as such", () => {
    expect(solverText("exact", "exact")).toBe("exact");
    expect(solverText("small_angle", "small_angle")).toBe("small angle");
    expect(solverText("small_angle", "exact")).toBe("small angle (preview while dragging)");
    expect(solverText(undefined, "exact")).toBe("—");
  });
});
