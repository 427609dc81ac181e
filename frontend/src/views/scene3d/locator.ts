// A ring around the rover when the rover itself is too small to find: at the route framing of a
// 200 m drive on the mission terrain it is a dark blob of 5-8 pixels on a dark crater floor. The
// ring keeps its size on screen (RING_PX) and is drawn over everything, and only while the rover
// spans fewer than SMALL_PX pixels; closer, the model speaks for itself.
import * as THREE from "three";

export const RING_PX = 30; // the ring's outer diameter on screen
export const SMALL_PX = 24; // a rover spanning fewer pixels than this gets the ring

/** Pixels the rover's ``span`` metres cover at ``distance`` metres with a vertical field of view of
 * ``fovDeg`` in a viewport ``heightPx`` pixels high. */
export function spanPixels(span: number, distance: number, fovDeg: number, heightPx: number): number {
  return (span * heightPx) / (2 * distance * Math.tan(THREE.MathUtils.degToRad(fovDeg) / 2));
}

/** The ring: white with a dark edge, so it reads on bright and dark ground alike. */
export function makeLocator(): THREE.Sprite {
  const size = 64, c = document.createElement("canvas");
  c.width = c.height = size;
  const g = c.getContext("2d")!;
  for (const [width, colour] of [[9, "rgba(0, 0, 0, 0.8)"], [4, "#ffffff"]] as const) {
    g.beginPath();
    g.arc(size / 2, size / 2, size / 2 - 6, 0, 2 * Math.PI);
    g.lineWidth = width;
    g.strokeStyle = colour;
    g.stroke();
  }
  const texture = new THREE.CanvasTexture(c);
  texture.colorSpace = THREE.SRGBColorSpace;
  const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: texture, sizeAttenuation: false, depthTest: false,
    depthWrite: false, transparent: true }));
  sprite.name = "rover locator";
  sprite.renderOrder = 10;
  sprite.visible = false;
  return sprite;
}

/** Show the ring at ``at`` while the rover of ``span`` metres is small on screen, at RING_PX. */
export function placeLocator(sprite: THREE.Sprite, at: THREE.Vector3 | null, span: number,
  camera: THREE.PerspectiveCamera, heightPx: number): void {
  const distance = at ? camera.position.distanceTo(at) : 0;
  sprite.visible = at !== null && heightPx > 0 && spanPixels(span, distance, camera.fov, heightPx) < SMALL_PX;
  if (!sprite.visible) return;
  sprite.position.copy(at!);
  // Without size attenuation a sprite's scale is in view units at distance 1: the frame is
  // 2 tan(fov / 2) of them high.
  const s = (RING_PX / heightPx) * 2 * Math.tan(THREE.MathUtils.degToRad(camera.fov) / 2);
  sprite.scale.set(s, s, 1);
}

export function disposeLocator(sprite: THREE.Sprite): void {
  sprite.material.map?.dispose();
  sprite.material.dispose();
}
