/// <reference types="vite/client" />
// The payload types come from the backend's pydantic models (make schemas → src/api/schema.d.ts,
// generated, never edited). A TypeScript file that declares a type of the same name with its own
// body is a hand-written copy that will drift from the server; aliases of the generated ones
// (`type Simulation = components["schemas"]["Simulation"]`) are how the app names them.
import { describe, expect, it } from "vitest";

const SCHEMA = import.meta.glob<string>("../src/api/schema.d.ts", { query: "?raw", import: "default", eager: true });
const SOURCES = import.meta.glob<string>(["../src/**/*.ts", "!../src/api/schema.d.ts"],
  { query: "?raw", import: "default", eager: true });

/** The names under `components.schemas` of the generated file. */
export function schemaNames(schema: string): Set<string> {
  const start = schema.indexOf("    schemas: {");
  if (start < 0) throw new Error("no components.schemas in schema.d.ts");
  const end = schema.indexOf("\n    };", start);
  return new Set([...schema.slice(start, end).matchAll(/^ {8}(\w+): /gm)].map((m) => m[1]));
}

/**
 * The declarations in ``text`` of a type named like a schema with a body of their own: every such
 * interface, and every such type alias whose right-hand side has an object type (``{``) in it.
 */
export function ownCopies(names: Set<string>, text: string): string[] {
  const found: string[] = [];
  for (const m of text.matchAll(/^[ \t]*(?:export\s+)?(?:declare\s+)?(interface|type)\s+([A-Za-z_$][\w$]*)\b/gm)) {
    const [, kind, name] = m;
    if (!names.has(name)) continue;
    if (kind === "interface" || /{/.test(aliasedType(text, m.index! + m[0].length))) found.push(`${kind} ${name}`);
  }
  return found;
}

/** The right-hand side of the type alias whose ``=`` follows ``from``, up to its ``;`` outside braces. */
function aliasedType(text: string, from: number): string {
  const start = text.indexOf("=", from) + 1;
  let depth = 0;
  for (let i = start; i < text.length; i++) {
    const c = text[i];
    if (c === "{" || c === "(" || c === "[" || c === "<") depth++;
    else if (c === "}" || c === ")" || c === "]" || c === ">") depth--;
    else if ((c === ";" || c === "\n") && depth <= 0 && text.slice(start, i).trim()) return text.slice(start, i);
  }
  return text.slice(start);
}

describe("no hand-written copies of generated types", () => {
  const names = schemaNames(Object.values(SCHEMA)[0]);

  it("reads the schema's names", () => {
    expect(names.size).toBeGreaterThan(20);
    for (const name of ["Simulation", "Proposal", "Session", "PlanEvent", "Suggestion", "Hazard"]) expect(names).toContain(name);
  });

  it("tells a copy from an alias", () => {
    const n = new Set(["Simulation", "Session", "Proposal"]);
    expect(ownCopies(n, 'export type Simulation = components["schemas"]["Simulation"];')).toEqual([]);
    expect(ownCopies(n, 'type Session = Schemas["Session"];\nexport type Mine = { a: 1 };')).toEqual([]);
    expect(ownCopies(n, "export interface Simulation {\n  revision: number;\n}")).toEqual(["interface Simulation"]);
    expect(ownCopies(n, "  type Session = { username: string };")).toEqual(["type Session"]);
    expect(ownCopies(n, 'export type Proposal = Omit<components["schemas"]["Proposal"], "ok"> & {\n  ok: boolean;\n};'))
      .toEqual(["type Proposal"]);
  });

  it("finds none under src/ outside api/schema.d.ts", () => {
    const copies = Object.entries(SOURCES).flatMap(([path, text]) =>
      ownCopies(names, text).map((d) => `${path.replace("../src/", "src/")}: ${d}`));
    expect(copies).toEqual([]);
  });
});
