// Run by tests/test_arrow_columns.py against a live server (WITS_URL, WITS_TOKEN, WITS_PLAN, WITS_TERRAIN):
// the web app's Arrow decoder gives exactly the JSON answer of the same request. Not part of `npm test`
// (it needs the server), so its name does not end in .test.ts; pytest runs it with vitest.live.config.ts.
import { describe, expect, it } from "vitest";
import { ARROW, fromArrow } from "../../src/api/columns";

const env = process.env;
const auth = { authorization: `Bearer ${env.WITS_TOKEN}` };

async function both(path: string, init: RequestInit = {}): Promise<[unknown, unknown]> {
  const asJson = await fetch(env.WITS_URL + path, { ...init, headers: { ...auth, ...init.headers } });
  const asArrow = await fetch(env.WITS_URL + path, { ...init, headers: { ...auth, ...init.headers, accept: ARROW } });
  expect(asArrow.headers.get("content-type")).toBe(ARROW);
  return [await asJson.json(), fromArrow(await asArrow.arrayBuffer())];
}

describe("the Arrow stream, decoded by the web app", () => {
  for (const what of ["simulation", "state"]) {
    it(`gives the JSON answer of GET …/${what}`, async () => {
      const [json, decoded] = await both(`/api/plans/${env.WITS_PLAN}/${what}`);
      expect(decoded).toEqual(json);
    });
  }

  it("gives the JSON answer of POST /api/simulate", async () => {
    const body = JSON.stringify({ terrain_id: Number(env.WITS_TERRAIN), step: 0.1,
      waypoints: [{ x: 5, y: 20 }, { x: 35, y: 20 }, { x: 35, y: 8 }] });
    const [json, decoded] = await both("/api/simulate", { method: "POST", body,
      headers: { "content-type": "application/json" } });
    expect(decoded).toEqual(json);
  });
});
