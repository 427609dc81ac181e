// Hazards under the pointer in the 3D view: the comment as the canvas' tooltip on hover, and the
// hazard's window on a click (a press and release in place, not the end of an orbit).
import * as THREE from "three";
import type { Hazard } from "../../api/client";
import { isClick } from "./changes";
import type { Stage } from "./stage";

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
