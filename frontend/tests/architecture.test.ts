/// <reference types="vite/client" />
// The frontend's layering, read from the sources: views and panels depend only on state/, api/ and
// ui/ (never on each other), ui/ on no state/, only the 3D view imports three.js, only api/ calls
// fetch. A rule broken here is a dependency someone will trip over later, so it fails the suite now.
import { describe, expect, it } from "vitest";

// Every source under src/ as text (Vite reads them; the tests need no Node types).
const TEXTS = import.meta.glob<string>(["../src/**/*.ts", "!../src/**/*.d.ts"], { query: "?raw", import: "default", eager: true });
const SOURCES = new Map(Object.entries(TEXTS).map(([path, text]) => [path.replace("../src/", ""), text]));

/** ``path`` joined onto the folder of ``from`` (both under src/), with ./ and ../ resolved. */
function join(from: string, path: string): string {
  const parts = from.split("/").slice(0, -1);
  for (const p of path.split("/")) {
    if (p === "..") parts.pop();
    else if (p !== ".") parts.push(p);
  }
  return parts.join("/");
}

/** Each import of ``file``: the module as written, and for a relative one the path under src/. */
function importsOf(file: string): { spec: string; target: string | null }[] {
  return [...SOURCES.get(file)!.matchAll(/^\s*(?:import|export)\s[^;]*?from\s+"([^"]+)"|^\s*import\s+"([^"]+)"/gm)].map((m) => {
    const spec = m[1] ?? m[2];
    return { spec, target: spec.startsWith(".") ? join(file, spec) : null };
  });
}


/** "views/overhead" for a file of the overhead view, "panels" for a panel, "state" … */
const area = (path: string) => (path.startsWith("views/") ? path.split("/").slice(0, 2).join("/") : path.split("/")[0]);

describe("layering", () => {
  const files = [...SOURCES.keys()];

  it("finds the sources", () => {
    expect(files).toEqual(expect.arrayContaining(["main.ts", "views/overhead/index.ts", "panels/pathCheck.ts"]));
  });

  it("views and panels import only state/, api/, ui/ and their own folder", () => {
    const wrong = files.filter((f) => /^(views|panels)\//.test(f)).flatMap((f) =>
      importsOf(f).filter((i) => i.target !== null && !["state", "api", "ui"].includes(area(i.target))
        && (area(i.target) !== area(f) || area(f) === "panels")).map((i) => `${f} → ${i.spec}`));
    expect(wrong).toEqual([]);
  });

  it("state/, api/ and ui/ import no view, panel or page", () => {
    const wrong = files.filter((f) => /^(state|api|ui)\//.test(f)).flatMap((f) =>
      importsOf(f).filter((i) => i.target !== null && /^(views|panels|app)\b/.test(i.target)).map((i) => `${f} → ${i.spec}`));
    expect(wrong).toEqual([]);
  });

  it("ui/ imports nothing of state/: it draws what it is given, so any view or panel can use it", () => {
    const wrong = files.filter((f) => f.startsWith("ui/")).flatMap((f) =>
      importsOf(f).filter((i) => i.target !== null && area(i.target) === "state").map((i) => `${f} → ${i.spec}`));
    expect(wrong).toEqual([]);
  });

  it("only the 3D view imports three.js", () => {
    const wrong = files.filter((f) => !f.startsWith("views/scene3d/"))
      .filter((f) => importsOf(f).some((i) => i.spec === "three" || i.spec.startsWith("three/")));
    expect(wrong).toEqual([]);
  });

  it("only api/ calls fetch", () => {
    const wrong = files.filter((f) => !f.startsWith("api/") && /\bfetch\(/.test(SOURCES.get(f)!));
    expect(wrong).toEqual([]);
  });
});
