// Where the 3D view looks when it opens (pure, Vitest): from the south, ELEVATION_DEG above the
// horizon. With a route, at the route: its waypoints' box grown by a margin (and to at least
// MIN_SIDE metres) inside the middle of the frame, so the whole route, the rover at its start and
// the hazards beside it are in view at the scale they are drawn at (a 200 m drive on a 16 km terrain
// is not a dot). Without one, the whole terrain with its far edge at the top of the frame (no band
// of sky). Also the width the path ribbon is drawn at: the rover's swath.
import * as THREE from "three";

export const ELEVATION_DEG = 60;
const MARGIN = 0.08; // of the route box's side, each side
const MIN_SIDE = 24; // metres: a short route is framed with its surroundings
// The route box stays within these NDC bounds: clear of the corner buttons at the top and of the
// frame's edges; the close-up inset moves out of the rover's way itself.
const NDC_X = 0.88, NDC_TOP = 0.78, NDC_BOTTOM = -0.92;
const SKY_TOP = 0.97; // the terrain's far edge at least this high in the frame: no band of sky above it

/** A box in the shifted world (metres from the terrain's centre; heights from the terrain's lowest). */
export interface Box { x0: number; y0: number; x1: number; y1: number; z0?: number; z1?: number }

export interface Framing { position: THREE.Vector3; target: THREE.Vector3 }

/** The waypoints' box in the shifted world, its heights from ``heightAt`` where known (else the
 * terrain's whole range is assumed), or null for fewer than two waypoints. */
export function routeBox(waypoints: { x: number; y: number }[], origin: { x: number; y: number; z: number },
  heightAt: (x: number, y: number) => number | null = () => null): Box | null {
  if (waypoints.length < 2) return null;
  const xs = waypoints.map((w) => w.x - origin.x), ys = waypoints.map((w) => w.y - origin.y);
  const zs = waypoints.map((w) => heightAt(w.x, w.y)).filter((z): z is number => z !== null).map((z) => z - origin.z);
  const box: Box = { x0: Math.min(...xs), y0: Math.min(...ys), x1: Math.max(...xs), y1: Math.max(...ys) };
  return zs.length === waypoints.length ? { ...box, z0: Math.min(...zs), z1: Math.max(...zs) + 2 } : box;
}

/** The box grown by the margin and to at least MIN_SIDE a side, about its centre. */
export function grown(b: Box): Box {
  const cx = (b.x0 + b.x1) / 2, cy = (b.y0 + b.y1) / 2;
  const w = Math.max(MIN_SIDE, (b.x1 - b.x0) * (1 + 2 * MARGIN)), h = Math.max(MIN_SIDE, (b.y1 - b.y0) * (1 + 2 * MARGIN));
  return { x0: cx - w / 2, y0: cy - h / 2, x1: cx + w / 2, y1: cy + h / 2 };
}

/**
 * The camera for the terrain of ``size`` metres and ``relief`` (its heights run from 0 to ``relief``
 * in the shifted world) and the route's box ``route`` (or null): ``camera`` gives the field of view
 * and aspect and is left where the framing puts it.
 */
export function framing(camera: THREE.PerspectiveCamera, size: number, relief: number, route: Box | null): Framing {
  const up = THREE.MathUtils.degToRad(ELEVATION_DEG);
  const dir = new THREE.Vector3(0, -Math.cos(up), Math.sin(up));
  const target = new THREE.Vector3();
  const box = route && grown(route);
  const extent = box ? Math.max(box.x1 - box.x0, box.y1 - box.y0) : size;
  let points: THREE.Vector3[];
  let fits: (p: THREE.Vector3) => boolean;
  if (box) {
    const b = box;
    const z0 = route!.z0 ?? 0, z1 = route!.z1 ?? relief;
    target.set((b.x0 + b.x1) / 2, (b.y0 + b.y1) / 2, (z0 + z1) / 2);
    points = [];
    for (const x of [b.x0, b.x1]) for (const y of [b.y0, b.y1]) for (const z of [z0, z1]) points.push(new THREE.Vector3(x, y, z));
    fits = (p) => Math.abs(p.x) <= NDC_X && p.y <= NDC_TOP && p.y >= NDC_BOTTOM;
  } else {
    // The far edge (at its highest) just inside the top; the near corners may fall outside.
    points = [-size / 2, size / 2].map((x) => new THREE.Vector3(x, size / 2, relief));
    fits = (p) => p.y <= SKY_TOP;
  }
  const inside = (d: number) => {
    camera.position.copy(dir).multiplyScalar(d).add(target);
    camera.lookAt(target);
    camera.updateMatrixWorld();
    return points.every((p) => { const q = p.clone().project(camera); return Math.abs(q.z) < 1 && fits(q); });
  };
  // Coming closer pushes the points out of the frame: the closest distance that keeps them inside.
  let near = extent * 0.2, far = extent * 8;
  for (let i = 0; i < 40; i++) {
    const mid = (near + far) / 2;
    if (inside(mid)) far = mid; else near = mid;
  }
  inside(far);
  if (box) noSky(camera, dir, far, size, relief, target, points);
  return { position: camera.position.clone(), target };
}

/**
 * A route that spans most of its terrain, framed at the route, shows the terrain's far edge below the
 * top of the frame and background above it (a band of sky at 2560 × 1440 on the 200 m plan). Looking a
 * little further south lifts everything in the frame: the far edge to the top, the route's box with it,
 * which may then reach under the corner buttons (no higher than the far edge), never out of the frame.
 * Lifted so, the route leaves an empty band at the bottom (black below the terrain's near edge): the
 * camera then comes as close as the lifted route still fits, so the ground fills the frame. ``target``
 * is moved with the look.
 */
function noSky(camera: THREE.PerspectiveCamera, dir: THREE.Vector3, distance: number, size: number, relief: number,
  target: THREE.Vector3, points: THREE.Vector3[]): void {
  const edge = [-size / 2, 0, size / 2].map((x) => new THREE.Vector3(x, size / 2, relief));
  const look = (d: number, shift: number) => {
    const at = target.clone().setY(target.y - shift);
    camera.position.copy(dir).multiplyScalar(d).add(at);
    camera.lookAt(at);
    camera.updateMatrixWorld();
  };
  const skyless = () => Math.max(...edge.map((p) => p.clone().project(camera).y)) >= SKY_TOP;
  const routeFits = () => points.every((p) => {
    const q = p.clone().project(camera);
    return Math.abs(q.z) < 1 && Math.abs(q.x) <= NDC_X && q.y <= SKY_TOP && q.y >= NDC_BOTTOM;
  });
  /** The smallest southward shift that lifts the far edge to the top at distance ``d``. */
  const shiftAt = (d: number) => {
    look(d, 0);
    if (skyless()) return 0;
    let lo = 0, hi = size;
    for (let i = 0; i < 40; i++) {
      const mid = (lo + hi) / 2;
      look(d, mid);
      if (skyless()) hi = mid; else lo = mid;
    }
    return hi;
  };
  const fitsAt = (d: number, shift = shiftAt(d)) => { look(d, shift); return skyless() && routeFits() ? shift : null; };
  const first = shiftAt(distance);
  if (first === 0 || fitsAt(distance, first) === null) { look(distance, 0); return; } // no sky, or the route before it
  let near = distance * 0.2, far = distance;
  for (let i = 0; i < 40; i++) {
    const mid = (near + far) / 2;
    if (fitsAt(mid) !== null) far = mid; else near = mid;
  }
  const shift = fitsAt(far)!;
  look(far, shift);
  target.y -= shift;
}

/** The path ribbon's width: the rover's swath (its outer wheel edges), or 2 m before its geometry. */
export function ribbonWidth(rover: { wheels: { middle: { y: number } }; wheel_width: number } | null): number {
  return rover ? 2 * Math.abs(rover.wheels.middle.y) + rover.wheel_width : 2;
}
