import { describe, expect, it } from "vitest";
import { reconnects } from "../src/api/live";

describe("the plan socket's reconnection", () => {
  it("opens again after a drop or a server going away", () => {
    for (const code of [1000, 1001, 1006, 1011, 1012]) expect(reconnects(code)).toBe(true);
  });

  it("stops when the server refused it: asking again would be refused again", () => {
    for (const code of [4401, 4403, 4404]) expect(reconnects(code)).toBe(false);
  });
});
