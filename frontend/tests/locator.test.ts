import * as THREE from "three";
import { describe, expect, it } from "vitest";
import { placeLocator, RING_PX, SMALL_PX, spanPixels } from "../src/views/scene3d/locator";

function camera(distance: number): THREE.PerspectiveCamera {
  const c = new THREE.PerspectiveCamera(50, 452 / 292, 0.05, 1e5);
  c.position.set(0, -distance, 0);
  c.lookAt(0, 0, 0);
  c.updateMatrixWorld();
  return c;
}

describe("the rover's locator ring", () => {
  it("measures the rover's span on screen from the frame's height in metres at its distance", () => {
    // 50° vertical: at 100 m the frame is 2 · 100 · tan 25° = 93.3 m high, over 292 pixels.
    expect(spanPixels(3, 100, 50, 292)).toBeCloseTo((3 / (200 * Math.tan((25 * Math.PI) / 180))) * 292, 6);
  });

  it("rings a 3 m rover 190 m away at 1280 x 720 (8 pixels), not one 10 m away (88 pixels)", () => {
    const sprite = new THREE.Sprite();
    const at = new THREE.Vector3(0, 0, 0);
    placeLocator(sprite, at, 3, camera(190), 292);
    expect(spanPixels(3, 190, 50, 292)).toBeLessThan(SMALL_PX);
    expect(sprite.visible).toBe(true);
    // RING_PX on screen: project its edge.
    const c = camera(190);
    const edge = new THREE.Vector3(sprite.scale.x / 2 * 190, 0, 0).project(c); // view units × distance
    expect(edge.x * (292 * c.aspect) / 2 * 2).toBeCloseTo(RING_PX, 4);
    placeLocator(sprite, at, 3, camera(10), 292);
    expect(sprite.visible).toBe(false);
  });

  it("shows nothing without a rover", () => {
    const sprite = new THREE.Sprite();
    placeLocator(sprite, null, 3, camera(190), 292);
    expect(sprite.visible).toBe(false);
  });
});
