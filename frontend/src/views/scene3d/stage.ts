// The 3D view's renderer, scene, lights, camera and orbit controls, set up for a software
// renderer (one pixel per CSS pixel, no antialiasing), or null where the browser has no WebGL;
// and what the pointer points at on its canvas (the hazards).
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import type { Hazard } from "../../api/client";
import { isClick } from "./changes";
import { type Box, framing } from "./framing";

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

/** Put the camera where ``framing`` (framing.ts) frames the terrain of ``size`` and ``relief`` and the route's box. */
export function frameTerrain({ camera, controls }: Stage, size: number, relief: number, route: Box | null): void {
  const { position, target } = framing(camera, size, relief, route);
  camera.position.copy(position);
  controls.target.copy(target);
  controls.update();
}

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
