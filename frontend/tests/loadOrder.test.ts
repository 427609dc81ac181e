// The 3D terrain's load order on a mission-scale terrain (issue 24): with a 200 m route framed on a
// 16 km terrain, the ground where the camera looks must reach its wanted zoom after a few loads, not
// after every far leaf of the selection (before, the coarsest tile, 64 m a texel, stood in for the
// route's ground until the last of ~100 chunks had arrived).
import { describe, expect, it } from "vitest";
import * as THREE from "three";
import { terrainCamera } from "../src/views/scene3d/chunks";
import { Camera, Chunk, chunkBounds, cover, key, loadOrder, select, Selection, TileGrid } from "../src/views/scene3d/quadtree";

// benchmarks/mission_data.py's terrain: 1 m DEM cells, 8192 × 16384 m, a 0.25 m ortho (maxzoom 8).
const G: TileGrid = { west: 1000000, north: -250000, east: 1008192, south: -266384, tileSize: 256,
  minzoom: 0, maxzoom: 8, heightZoom: 6, cellSize: 1, zMin: -108, zMax: 114 };
const OPTIONS = { quads: 16, threshold: 16, maxChunks: 200 };
const TARGET: [number, number, number] = [1004096, -258192, 0]; // the route's middle

/** A camera looking at TARGET from the south, 60° above the horizon, ``d`` metres away (the 3D view's
 * route framing, framing.ts), with the 292-pixel-high canvas of a 1280 × 720 window. */
function fromSouth(d: number): Camera {
  const up = Math.PI / 3;
  const camera = new THREE.PerspectiveCamera(50, 452 / 292, 0.05, 1e5);
  camera.up.set(0, 0, 1);
  camera.position.set(0, -d * Math.cos(up), d * Math.sin(up));
  camera.lookAt(0, 0, 0);
  camera.updateProjectionMatrix();
  return terrainCamera(camera, new THREE.Vector3(...TARGET), 292);
}

const contains = (c: Chunk, x: number, y: number) => {
  const [w, s, e, n] = chunkBounds(G, c);
  return x >= w && x < e && y > s && y <= n;
};

const D = 190; // metres from the camera to TARGET: the framing of the mission plan at 1280 × 720
const PIXEL = (2 * D * Math.tan((25 * Math.PI) / 180)) / 292; // metres a screen pixel covers at TARGET
const texel = (c: Chunk) => G.cellSize * 2 ** (G.heightZoom - Math.min(c.z, G.maxzoom));

/** Loads one at a time in ``order``'s order from the root alone; the zoom drawn at TARGET after each
 * load, until it is the selection's own leaf there. */
function zoomsAtTarget(sel: Selection, order: (loaded: Set<string>) => string[]): Chunk[] {
  const loaded = new Set(["0/0/0"]);
  const leaf = sel.leaves.find((c) => contains(c, TARGET[0], TARGET[1]))!;
  const out: Chunk[] = [];
  for (let n = 0; n < 1000; n++) {
    const drawn = cover(G, sel, (k) => loaded.has(k)).find((c) => contains(c, TARGET[0], TARGET[1]))!;
    out.push(drawn);
    if (key(drawn) === key(leaf)) return out;
    const next = order(loaded)[0];
    if (next === undefined) throw new Error("nothing left to load");
    loaded.add(next);
  }
  throw new Error("never fine");
}

describe("loadOrder", () => {
  const sel = select(G, fromSouth(D), OPTIONS);
  const ours = zoomsAtTarget(sel, (loaded) => loadOrder(sel, (k) => !loaded.has(k)));
  // The leaves alone by priority, each after the root, and a stand-in wanted for every leaf in sight
  // or not: the order and the cover before.
  const before = zoomsAtTarget({ ...sel, hidden: new Set() }, (loaded) => sel.leaves.map(key).filter((k) => !loaded.has(k))
    .sort((a, b) => sel.priority.get(b)! - sel.priority.get(a)!));
  const sharp = (zooms: Chunk[]) => zooms.findIndex((c) => texel(c) <= PIXEL); // loads until a texel ≤ a pixel

  it("wants the ortho's own pixels where the camera looks", () => {
    const leaf = sel.leaves.find((c) => contains(c, TARGET[0], TARGET[1]))!;
    expect(texel(leaf)).toBe(0.25);
    expect(PIXEL).toBeGreaterThan(0.5);
  });

  it("refines the ground where the camera looks zoom by zoom, sharp after a quarter of the loads", () => {
    const zooms = ours.map((c) => c.z);
    expect(zooms).toEqual([...zooms].sort((a, b) => a - b)); // never coarser again
    expect(new Set(zooms).size).toBeGreaterThanOrEqual(8); // through the zooms, not in one jump
    expect(sharp(ours)).toBeGreaterThan(0);
    expect(sharp(ours)).toBeLessThanOrEqual(sel.leaves.length / 4);
    // Before: the root (64 m texels) until every leaf of the selection had arrived.
    expect(new Set(before.slice(0, -1).map((c) => c.z))).toEqual(new Set([0]));
    expect(sharp(before)).toBeGreaterThanOrEqual(sel.leaves.length - 1);
  });

  it("puts a split chunk before its children and never asks for what is loaded", () => {
    const order = loadOrder(sel, (k) => k !== "0/0/0");
    expect(order).not.toContain("0/0/0");
    const at = new Map(order.map((k, i) => [k, i]));
    for (const leaf of sel.leaves) {
      const up = { z: leaf.z - 1, x: leaf.x >> 1, y: leaf.y >> 1 };
      if (sel.internal.has(key(up)) && key(up) !== "0/0/0") expect(at.get(key(up))!).toBeLessThan(at.get(key(leaf))!);
    }
    expect(new Set(order).size).toBe(order.length);
  });

  it("loads no split chunk whose leaves are all out of sight, and draws nothing for a hidden leaf meanwhile", () => {
    // The frustum's west plane at the terrain's middle: the west half is out of sight.
    const cam = { ...fromSouth(190), planes: [[1, 0, 0, -1004000]] as [number, number, number, number][] };
    const s = select(G, cam, OPTIONS);
    expect(s.hidden.size).toBeGreaterThan(0);
    const order = loadOrder(s, () => true);
    for (const k of order) if (s.internal.has(k)) {
      const [w, , e] = chunkBounds(G, { z: Number(k.split("/")[0]), x: Number(k.split("/")[1]), y: Number(k.split("/")[2]) });
      expect(e).toBeGreaterThan(1004000 - 1e-6 * (e - w));
    }
    // Every visible leaf loaded, no hidden one: the visible leaves are drawn, not the root in their place.
    const drawn = cover(G, s, (k) => k === "0/0/0" || (!s.hidden.has(k) && s.leaves.some((c) => key(c) === k)));
    expect(drawn.map(key).sort()).toEqual(s.leaves.map(key).filter((k) => !s.hidden.has(k)).sort());
  });
});
