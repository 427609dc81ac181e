// The 3D view's renderer, scene, lights, camera and orbit controls, set up for a software
// renderer (one pixel per CSS pixel, no antialiasing), or null where the browser has no WebGL;
// and what the pointer points at on its canvas (the hazards).
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import type { Hazard } from "../../api/client";
import { isClick } from "./changes";

export interface Stage {
  renderer: THREE.WebGLRenderer;
  scene: THREE.Scene;
  camera: THREE.PerspectiveCamera;
  controls: OrbitControls;
}

/** The stage, its canvas first in ``wrap``; ``size`` (metres) places the camera over the terrain. */
export function createStage(wrap: HTMLElement, size: number): Stage | null {
  let renderer: THREE.WebGLRenderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
  } catch {
    return null;
  }
  renderer.setPixelRatio(1); // software rendering: pixels are the cost
  renderer.outputColorSpace = THREE.LinearSRGBColorSpace;
  renderer.domElement.setAttribute("aria-label", "3D view of the terrain, path and rover");
  renderer.domElement.setAttribute("role", "img");
  wrap.prepend(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x1a1310);
  scene.add(new THREE.HemisphereLight(0xfff2e6, 0x3a2a20, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.8);
  sun.position.set(-1, 1, 2);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(50, 1, 0.05, 1e5);
  camera.up.set(0, 0, 1); // the world is z-up (docs/design.md §3)
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.enableDamping = false;
  camera.position.set(0, -size * 0.75, size * 0.55);
  controls.target.set(0, 0, 0);
  controls.update();
  renderer.domElement.tabIndex = 0;
  controls.listenToKeyEvents(renderer.domElement); // arrow keys pan, as in the overhead view
  return { renderer, scene, camera, controls };
}

/**
 * Frame the terrain: the camera looks at its centre from the south, ``ELEVATION_DEG`` above the
 * horizon, from the distance at which the terrain's far edge (at its highest) is just inside the top
 * of the frame: the picture is terrain to its top row, not sky (the seed's view was half sky); the
 * near corners may fall outside, and the user zooms out for them. ``size`` and ``relief`` in metres.
 */
export function frameTerrain({ camera, controls }: Stage, size: number, relief: number): void {
  const up = THREE.MathUtils.degToRad(ELEVATION_DEG);
  const dir = new THREE.Vector3(0, -Math.cos(up), Math.sin(up));
  const farEdge = [-size / 2, size / 2].map((x) => new THREE.Vector3(x, size / 2, relief));
  const top = (d: number) => {
    camera.position.copy(dir).multiplyScalar(d);
    camera.lookAt(0, 0, 0);
    camera.updateMatrixWorld();
    return Math.max(...farEdge.map((p) => p.clone().project(camera).y));
  };
  // Coming closer lifts the far edge in the frame: the closest distance that keeps it below the top.
  let near = size * 0.2, far = size * 6;
  for (let i = 0; i < 32; i++) {
    const mid = (near + far) / 2;
    if (top(mid) > 0.97) near = mid; else far = mid;
  }
  top(far);
  controls.target.set(0, 0, 0);
  controls.update();
}

const ELEVATION_DEG = 60;

/** Size the canvas to ``wrap`` (at least 160 px a side) and the camera's aspect to it. */
export function fitStage({ renderer, camera }: Stage, wrap: HTMLElement): void {
  const r = wrap.getBoundingClientRect();
  const w = Math.max(160, Math.floor(r.width)), h = Math.max(160, Math.floor(r.height));
  renderer.setSize(w, h);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}

/**
 * Hazards under the pointer: the comment as the canvas' tooltip on hover, and ``open`` on a click
 * (a press and release in place, not the end of an orbit).
 */
export function pickHazards({ renderer, camera }: Stage, group: () => THREE.Group | null,
  byId: (id: number) => Hazard | undefined, open: (hazard: Hazard) => void): void {
  const canvas = renderer.domElement;
  const raycaster = new THREE.Raycaster();
  const hazardUnder = (e: PointerEvent): Hazard | null => {
    const hazards = group();
    if (!hazards) return null;
    const r = canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
    raycaster.setFromCamera(ndc, camera);
    const hit = raycaster.intersectObjects(hazards.children, false).find((h) => h.object.userData.hazardId !== undefined);
    return hit ? byId(hit.object.userData.hazardId) ?? null : null;
  };
  let pressedAt: [number, number] | null = null;
  canvas.addEventListener("pointermove", (e) => {
    if (e.buttons) return;
    const h = hazardUnder(e);
    canvas.title = h ? h.comment || "hazard" : "";
  });
  canvas.addEventListener("pointerdown", (e) => { pressedAt = [e.clientX, e.clientY]; });
  canvas.addEventListener("pointerup", (e) => {
    const still = isClick(pressedAt, [e.clientX, e.clientY]);
    pressedAt = null;
    const h = still ? hazardUnder(e) : null;
    if (h) open(h);
  });
}
