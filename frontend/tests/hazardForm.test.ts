import { describe, expect, it } from "vitest";
import { ApiError, type Hazard, type Heights, type Suggestion } from "../src/api/client";
import { EditAgain, KeptTheirs } from "../src/state/conflicts";
import { afterFailedSave, type Editing, HeightPrefill, readHazard, shownFor } from "../src/state/hazardForm";

const hazard = (over: Partial<Hazard> = {}): Hazard =>
  ({ id: 7, x: 3, y: 4, z: 1.5, radius: 2, comment: "boulder", source: "manual", version: 3, ...over }) as unknown as Hazard;
const suggestion = (z: number | null): Suggestion =>
  ({ x: 7, y: 8, z, radius: 0.75, comment: "rock", kind: "rock", value: 0.3 }) as Suggestion;
const texts = (over: Partial<Record<"x" | "y" | "z" | "radius" | "comment", string>> = {}) =>
  ({ x: "1", y: "2", z: "", radius: "1.0", comment: "", ...over });
// A 1 x 1 grid over x in [0, 10], y in [0, 10] holding 4.25.
const heights: Heights = { z: new Float32Array([4.25]), rows: 1, cols: 1, cell: [10, 10], origin: [0, 10] } as Heights;

describe("what the window shows", () => {
  it("a new hazard: the clicked centre, radius 1.0, no comment, the height still to be found, no Delete", () => {
    expect(shownFor({ hazard: null, x: 1.234, y: 5 })).toEqual({
      texts: { x: "1.23", y: "5.00", z: "", radius: "1.0", comment: "" }, deletable: false, lookUpHeight: true });
  });
  it("a stored hazard: its own values, Delete offered, no look-up", () => {
    const h = hazard();
    expect(shownFor({ hazard: h, x: 3, y: 4 })).toEqual({
      texts: { x: "3.00", y: "4.00", z: "1.50", radius: "2", comment: "boulder" }, deletable: true, lookUpHeight: false });
  });
  it("the user's draft over the colleague's hazard it is made again on", () => {
    const draft = { x: 9, y: 9, z: null, radius: 4, comment: "mine", source: "manual" as const };
    const shown = shownFor({ hazard: hazard(), x: 9, y: 9, draft });
    expect(shown.texts).toEqual({ x: "9.00", y: "9.00", z: "", radius: "4", comment: "mine" });
    expect(shown.lookUpHeight).toBe(false); // the draft's empty height is the user's choice
  });
  it("a suggestion: its values; its height is looked up only when it has none", () => {
    expect(shownFor({ hazard: null, x: 7, y: 8, suggestion: suggestion(0.4) })).toEqual({
      texts: { x: "7.00", y: "8.00", z: "0.40", radius: "0.75", comment: "rock" }, deletable: false, lookUpHeight: false });
    expect(shownFor({ hazard: null, x: 7, y: 8, suggestion: suggestion(null) }).lookUpHeight).toBe(true);
  });
});

describe("reading the typed values", () => {
  it("gives the hazard, an empty height being the terrain's", () => {
    expect(readHazard(texts({ x: " 1.5 ", comment: "pit" }), null))
      .toEqual({ value: { x: 1.5, y: 2, z: null, radius: 1, comment: "pit", source: "manual" } });
    expect(readHazard(texts({ z: "0.3" }), null)).toMatchObject({ value: { z: 0.3 } });
  });
  it("refuses what is not a number, field by field", () => {
    expect(readHazard(texts({ x: "", y: "e", z: "high" }), null)).toEqual({ errors: {
      x: "a number is needed", y: "a number is needed", z: "a number, or empty for the terrain height" } });
  });
  it("refuses a radius of 0 or less, once the numbers are numbers", () => {
    expect(readHazard(texts({ radius: "0" }), null)).toEqual({ errors: { radius: "must be greater than 0" } });
    expect(readHazard(texts({ radius: "-1", x: "" }), null)).toEqual({ errors: { x: "a number is needed" } });
  });
  it("keeps a suggestion's and an auto hazard's provenance", () => {
    const fromSuggestion: Editing = { hazard: null, x: 7, y: 8, suggestion: suggestion(null) };
    expect(readHazard(texts(), fromSuggestion)).toMatchObject({ value: { source: "auto" } });
    expect(readHazard(texts(), { hazard: hazard({ source: "auto" }), x: 3, y: 4 })).toMatchObject({ value: { source: "auto" } });
    expect(readHazard(texts(), { hazard: hazard(), x: 3, y: 4 })).toMatchObject({ value: { source: "manual" } });
  });
});

describe("a save that did not go through", () => {
  it("stays open to edit again, closes when the user kept theirs", () => {
    expect(afterFailedSave(new EditAgain({}, {}))).toBe("stay");
    expect(afterFailedSave(new KeptTheirs())).toBe("close");
  });
  it("says why next to the field the refusal names, else next to the comment", () => {
    expect(afterFailedSave(new ApiError(422, "invalid", "outside the terrain", "x"))).toEqual({ field: "x", message: "outside the terrain" });
    expect(afterFailedSave(new ApiError(403, "forbidden", "viewers cannot edit", "role")))
      .toEqual({ field: "comment", message: "viewers cannot edit" });
    expect(afterFailedSave(new TypeError("offline"))).toEqual({ field: "comment", message: "cannot reach the server" });
  });
});

describe("the new hazard's height", () => {
  const at: Editing = { hazard: null, x: 5, y: 5 };
  it("is the point query's when there is one", async () => {
    const prefill = new HeightPrefill();
    prefill.show(at);
    expect(await prefill.lookUp(at, async () => 12.5, () => heights)).toBe(12.5);
    expect(prefill.mayFill(at, "")).toBe(true);
    expect(prefill.fromHeights(at, heights, "")).toBeNull(); // the grid did not answer: nothing to redo
  });
  it("is the grid's without a point query, and the grid's again when the heights arrive late", async () => {
    const prefill = new HeightPrefill();
    prefill.show(at);
    expect(await prefill.lookUp(at, () => Promise.reject(new Error("404")), () => null)).toBeNull();
    expect(prefill.fromHeights(at, heights, "")).toBe(4.25);
    expect(prefill.fromHeights(at, heights, "4.25")).toBeNull(); // filled already
  });
  it("never goes over what the user typed, nor into another hazard's window", async () => {
    const prefill = new HeightPrefill();
    prefill.show(at);
    await prefill.lookUp(at, () => Promise.reject(new Error("404")), () => null);
    prefill.type();
    expect(prefill.mayFill(at, "")).toBe(false);
    expect(prefill.fromHeights(at, heights, "")).toBeNull();
    const other: Editing = { hazard: null, x: 1, y: 1 };
    expect(prefill.show(other)).toBe(true);
    expect(prefill.show(other)).toBe(false); // the same window: not opened again
    expect(prefill.mayFill(at, "")).toBe(false);
    expect(prefill.mayFill(other, "")).toBe(true); // typing was in the other window
  });
});
