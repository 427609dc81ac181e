import { describe, expect, it } from "vitest";
import { ApiError, type Plan, type TerrainOut } from "../src/api/client";
import { KeptUpload, PlanCatalogue, planLine, refusedField, terrainActionError, terrainChoices, terrainNote } from "../src/state/planList";

const terrain = (id: number, over: Partial<TerrainOut> = {}): TerrainOut => ({ id, name: `t${id}`, kind: "synthetic",
  status: "ready", progress: 1, error: null, job_id: null, params: { seed: id, size_m: 100, cell_size: 0.1 }, ...over }) as TerrainOut;
const plan = (id: number, terrainId: number, rover: Plan["rover"] = "rocker-bogie"): Plan =>
  ({ id, name: `p${id}`, terrain_id: terrainId, rover, revision: 3 }) as Plan;

describe("a plan's line", () => {
  it("names its rover, its terrain and its revision", () => {
    expect(planLine(plan(1, 2), terrain(2, { name: "crater" }))).toBe(" — rocker-bogie on crater, revision 3");
  });
  it("names a rover given as an object by its key, and an unknown terrain by its id", () => {
    expect(planLine(plan(1, 9, { key: "mini" } as Plan["rover"]), undefined)).toBe(" — mini on terrain 9, revision 3");
  });
});

describe("a terrain that is not ready", () => {
  it("says nothing once ready (or unknown)", () => {
    expect(terrainNote(terrain(1))).toBeNull();
    expect(terrainNote(undefined)).toBeNull();
  });
  it("while preparing shows its progress, with Cancel only when it is a job", () => {
    expect(terrainNote(terrain(1, { status: "preparing", progress: 0.416, job_id: 8 }))).toEqual({
      text: " — terrain preparing 42 %", progress: 0.416,
      action: { what: "cancel", label: "Cancel preparation of t1", text: "Cancel" } });
    expect(terrainNote(terrain(1, { status: "preparing", progress: 0 }))?.action).toBeNull();
  });
  it("failed says why and offers to prepare it again", () => {
    expect(terrainNote(terrain(1, { status: "failed", error: "no DEM band" }))).toEqual({
      text: " — terrain preparation failed: no DEM band", progress: null,
      action: { what: "again", label: "Prepare t1 again", text: "Prepare again" } });
    expect(terrainNote(terrain(1, { status: "failed" }))?.text).toBe(" — terrain preparation failed: unknown error");
  });
  it("a refused Cancel says who may; other refusals say the server's words", () => {
    const t = terrain(1, { name: "crater" });
    expect(terrainActionError(new ApiError(404, "not_found", "no such job"), t, "cancel"))
      .toBe("Only whoever added crater, or an admin, can cancel its preparation.");
    expect(terrainActionError(new ApiError(404, "not_found", "no such terrain"), t, "again")).toBe("no such terrain");
    expect(terrainActionError(new TypeError("offline"), t, "cancel")).toBe("cannot reach the server");
  });
});

describe("the catalogue", () => {
  it("keeps each terrain's newest state, and polls the preparing ones", () => {
    const c = new PlanCatalogue();
    c.set([plan(1, 2)], [terrain(2, { status: "preparing", progress: 0.2 }), terrain(3)]);
    expect(c.preparing.map((t) => t.id)).toEqual([2]);
    c.update([terrain(2)]);
    expect(c.preparing).toEqual([]);
    expect(c.terrain(2)?.status).toBe("ready");
    expect(c.terrains.map((t) => t.id)).toEqual([2, 3]);
  });
  it("reuses the synthetic terrain of the same seed, size and cells, unless it failed", () => {
    const c = new PlanCatalogue();
    c.set([], [terrain(1, { params: { seed: 5, size_m: 100, cell_size: 0.1 } }),
      terrain(2, { params: { seed: 6, size_m: 200, cell_size: 0.1 } }),
      terrain(3, { params: { seed: 7, size_m: 100, cell_size: 0.1 }, status: "failed" }),
      terrain(4, { params: { seed: 8, size_m: 100, cell_size: 0.1 }, kind: "upload" })]);
    expect(c.synthetic(5)?.id).toBe(1);
    expect(c.synthetic(6)).toBeUndefined(); // another size
    expect(c.synthetic(7)).toBeUndefined(); // failed
    expect(c.synthetic(8)).toBeUndefined(); // not synthetic
  });
});

describe("the Existing choice", () => {
  it("offers every terrain but a failed one, saying which are still preparing", () => {
    expect(terrainChoices([terrain(1), terrain(2, { status: "failed" }), terrain(3, { status: "preparing", kind: "upload" })]))
      .toEqual([{ value: "1", label: "t1 (synthetic)" }, { value: "3", label: "t3 (upload, preparing)" }]);
  });
});

describe("an upload kept for a retry", () => {
  it("is reused for the very same files only, and forgotten once the plan is made", () => {
    const dem = new File(["x"], "dem.tif"), ortho = new File(["y"], "ortho.tif");
    const kept = new KeptUpload();
    expect(kept.of(dem, null)).toBeNull();
    kept.keep(dem, ortho, terrain(9));
    expect(kept.of(dem, ortho)?.id).toBe(9);
    expect(kept.of(dem, null)).toBeNull(); // the orthoimage was left out this time
    expect(kept.of(new File(["x"], "dem.tif"), ortho)).toBeNull(); // another file of the same name
    kept.clear();
    expect(kept.of(dem, ortho)).toBeNull();
  });
});

describe("where a refusal to create a plan is shown", () => {
  const refused = (field?: string, status = 422) => new ApiError(status, "invalid", "no", field);
  it("while uploading: next to the orthoimage, else the DEM (whose name the terrain takes), else the first field", () => {
    expect(refusedField(refused("ortho"), "terrain", true)).toBe("ortho");
    expect(refusedField(refused("dem"), "terrain", true)).toBe("dem");
    expect(refusedField(refused("name"), "terrain", true)).toBe("dem");
    expect(refusedField(refused("body", 413), "terrain", true)).toBe("dem");
    expect(refusedField(refused(undefined, 0), "terrain", true)).toBe("dem"); // the upload did not reach the server
    expect(refusedField(new TypeError("offline"), "terrain", true)).toBe("dem");
    expect(refusedField(refused(undefined, 403), "terrain", true)).toBe("name"); // a role that may not upload
  });
  it("otherwise next to the seed or the rover when they are the reason, else the plan name", () => {
    expect(refusedField(refused("seed"), "terrain", false)).toBe("seed");
    expect(refusedField(refused("rover"), "plan", true)).toBe("rover");
    expect(refusedField(refused("name"), "plan", true)).toBe("name");
    expect(refusedField(new TypeError("offline"), "plan", false)).toBe("name");
  });
});
