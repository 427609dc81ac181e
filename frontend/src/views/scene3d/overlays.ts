// What is drawn on the terrain: the path as a ribbon coloured per sample class, and the hazards as
// translucent yellow cylinders from the ground up to their height, their circle on the ground.
import * as THREE from "three";
import type { Simulation } from "../../api/client";
import type { components } from "../../api/schema";
import { CLASS_COLOURS, rgb } from "../../ui/colours";
import { type Built, rebuildFor } from "./changes";

const CLASS_RGB: Record<string, [number, number, number]> = Object.fromEntries(
  Object.entries(CLASS_COLOURS).map(([k, hex]) => [k, rgb(hex)]));
const LIFT = 0.06; // metres above the ground, so the ribbon does not flicker into the mesh
const MIN_TALL = 0.5; // metres: a hazard at ground level still stands out

/** A flat ribbon along the samples, ``width`` metres wide, draped on ``heights``. */
export type Ground = (x: number, y: number) => number | null;

export function pathRibbon(sim: Simulation, ground: Ground, origin: THREE.Vector3, width: number): THREE.Mesh | null {
  const c = sim.samples;
  if (!c) return null;
  const xs = c.x as number[], ys = c.y as number[], classes = c.hazard_class as string[];
  const n = xs.length;
  if (n < 2) return null;
  const positions = new Float32Array(n * 6), colours = new Float32Array(n * 6);
  for (let i = 0; i < n; i++) {
    const a = Math.max(0, i - 1), b = Math.min(n - 1, i + 1);
    let dx = xs[b] - xs[a], dy = ys[b] - ys[a];
    const len = Math.hypot(dx, dy) || 1;
    dx /= len; dy /= len;
    const z = (ground(xs[i], ys[i]) ?? origin.z) + LIFT - origin.z;
    const ox = -dy * width / 2, oy = dx * width / 2;
    positions.set([xs[i] - origin.x + ox, ys[i] - origin.y + oy, z, xs[i] - origin.x - ox, ys[i] - origin.y - oy, z], 6 * i);
    const rgb = CLASS_RGB[classes[i]] ?? CLASS_RGB.safe;
    colours.set([...rgb, ...rgb], 6 * i);
  }
  const index: number[] = [];
  for (let i = 0; i + 1 < n; i++) {
    const l = 2 * i, r = l + 1, l2 = l + 2, r2 = l + 3;
    index.push(l, r, l2, r, r2, l2);
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.BufferAttribute(positions, 3));
  geometry.setAttribute("color", new THREE.BufferAttribute(colours, 3));
  geometry.setIndex(index);
  const material = new THREE.MeshBasicMaterial({ vertexColors: true, side: THREE.DoubleSide,
    polygonOffset: true, polygonOffsetFactor: -2 });
  const mesh = new THREE.Mesh(geometry, material);
  mesh.name = "path";
  return mesh;
}

/** A stored hazard (with its id, for picking) or one the simulation reports. */
export type HazardShape = components["schemas"]["SimulatedHazard"] & { id?: number };

/**
 * One group holding every hazard: a translucent yellow cylinder of its radius from the ground up to
 * its height (a flat disc would vanish into the terrain it lies on), with its disc drawn on the
 * ground and a solid rim ``line`` metres wide inside its radius at the foot and on top (a thin
 * rim breaks into dots at a few pixels a metre; the outer edge is the radius, as stored).
 */
export function hazardGroup(hazards: HazardShape[], groundAt: Ground, origin: THREE.Vector3, line = 0.1): THREE.Group {
  const group = new THREE.Group();
  group.name = "hazards";
  const wall = new THREE.MeshBasicMaterial({ color: 0xffdc00, transparent: true, opacity: 0.3, side: THREE.DoubleSide,
    depthWrite: false });
  const rim = new THREE.MeshBasicMaterial({ color: 0xffdc00, side: THREE.DoubleSide });
  const faint = new THREE.MeshBasicMaterial({ color: 0xffdc00, transparent: true, opacity: 0.4, side: THREE.DoubleSide,
    depthWrite: false });
  for (const h of hazards) {
    const ground = groundAt(h.x, h.y);
    const centre = (h.z ?? ground ?? origin.z) - origin.z;
    // From the ground up to the hazard's height (at least MIN_TALL, so one at ground level still shows).
    const base = Math.min(ground === null ? centre : ground - origin.z, centre);
    const tall = Math.max(MIN_TALL, centre - base);
    const cylinder = new THREE.Mesh(new THREE.CylinderGeometry(h.radius, h.radius, tall, 48, 1, true), wall);
    cylinder.rotation.x = Math.PI / 2; // cylinders stand along +y; ours stand along +z
    cylinder.position.set(h.x - origin.x, h.y - origin.y, base + tall / 2);
    cylinder.userData.hazardId = h.id;
    const floor = new THREE.Mesh(new THREE.CircleGeometry(h.radius, 48), faint); // the circle on the ground
    floor.position.set(h.x - origin.x, h.y - origin.y, base + 0.02);
    floor.userData.hazardId = h.id;
    const tube = Math.min(h.radius / 3, Math.max(line, h.radius * 0.06)) / 2;
    const ring = new THREE.TorusGeometry(h.radius - tube, tube, 6, 48); // both rims
    const groundRing = new THREE.Mesh(ring, rim);
    groundRing.position.set(h.x - origin.x, h.y - origin.y, base + 0.02);
    const topRing = new THREE.Mesh(ring, rim);
    topRing.position.set(h.x - origin.x, h.y - origin.y, base + tall);
    group.add(cylinder, floor, groundRing, topRing);
  }
  return group;
}

/** Free the GPU buffers of everything under ``object``. */
export function disposeTree(object: THREE.Object3D): void {
  object.traverse((o) => {
    if (o instanceof THREE.Mesh) {
      o.geometry.dispose();
      for (const m of Array.isArray(o.material) ? o.material : [o.material]) m.dispose();
    }
  });
}

/** The path ribbon and the hazards in the scene, rebuilt only when what they show (or the ground) changed. */
export class Drapes {
  path: THREE.Mesh | null = null;
  hazards: THREE.Group | null = null;
  private built: Built | null = null;
  private builtWidth = 0;

  /** ``width``: the ribbon's, in metres (the hazards' rims are a quarter of it). */
  constructor(private scene: THREE.Scene, private origin: THREE.Vector3, public width: number) {}

  /** Bring the overlays to ``view`` on ``ground``; ``redrape``: the ground changed. True when anything was rebuilt. */
  sync(view: Built, ground: Ground, redrape: boolean): boolean {
    const rebuild = rebuildFor(this.built, view, redrape || this.width !== this.builtWidth);
    this.built = { simulation: view.simulation, hazards: view.hazards };
    this.builtWidth = this.width;
    if (rebuild.path) {
      if (this.path) { this.scene.remove(this.path); disposeTree(this.path); this.path = null; }
      this.path = view.simulation ? pathRibbon(view.simulation, ground, this.origin, this.width) : null;
      if (this.path) this.scene.add(this.path);
    }
    if (rebuild.hazards) {
      if (this.hazards) { this.scene.remove(this.hazards); disposeTree(this.hazards); }
      this.hazards = hazardGroup(view.hazards, ground, this.origin, this.width / 4);
      this.scene.add(this.hazards);
    }
    return rebuild.path || rebuild.hazards;
  }
}
