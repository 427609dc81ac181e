// The rover in the scene and the follow camera: the model is rebuilt only for another geometry,
// posed at the playback position, and when following, the camera is carried along with it so that
// the user can still orbit around the rover. Following is on by default: the camera joins the rover
// when the drive is played (before that the view shows the whole terrain), or at once when the user
// turns it on.
import * as THREE from "three";
import type { RoverGeometry } from "../../api/client";
import type { Pose } from "../../state/samples";
import { behindRover } from "./changes";
import type { Focus } from "./ground";
import { disposeLocator, makeLocator, placeLocator } from "./locator";
import { RoverModel } from "./rover";
import type { Stage } from "./stage";

export class RoverRig {
  model: RoverModel | null = null;
  following = true; // the user's choice (the Follow camera button)
  engaged = false; // the camera is with the rover now
  private geometry: RoverGeometry | null = null;
  private locator = makeLocator(); // a ring round the rover while it is too small to find

  constructor(private stage: Stage, private origin: THREE.Vector3) {
    stage.scene.add(this.locator);
  }

  /** Before a frame: the ring round the rover while it spans few pixels of the ``heightPx`` high view. */
  mark(heightPx: number): void {
    const m = this.model;
    placeLocator(this.locator, m?.root.visible ? m.root.position : null, m?.span ?? 0, this.stage.camera, heightPx);
  }

  /** The ring is drawn round the rover. */
  get marked(): boolean {
    return this.locator.visible;
  }

  /** Show the rover of geometry ``g``; true when the model was (re)built. */
  load(g: RoverGeometry | null): boolean {
    if (g === this.geometry || !g) return false;
    this.geometry = g;
    this.removeModel();
    this.model = new RoverModel(g);
    this.stage.scene.add(this.model.root);
    return true;
  }

  /** Pose the rover (hidden without a pose) and, when following, move the camera by as much. */
  place(pose: Pose | null): void {
    const m = this.model;
    if (!m) return;
    const before = m.root.position.clone();
    m.setPose(pose, this.origin);
    if (!this.engaged || !pose) return;
    const { camera, controls } = this.stage;
    camera.position.add(m.root.position.clone().sub(before));
    controls.target.copy(m.root.position);
    controls.update();
  }

  /** Turn the follow camera on or off; on, it starts behind the rover, looking at it. */
  toggleFollow(): boolean {
    this.following = !this.following;
    if (this.following) this.engage();
    else this.engaged = false;
    return this.following;
  }

  /** Put the camera behind the rover, looking at it, and carry it along from now on. */
  engage(): void {
    const m = this.model;
    if (!m?.root.visible) return;
    const { camera, controls } = this.stage;
    camera.position.set(...behindRover(m.root.position, m.root.rotation.z, m.span));
    controls.target.copy(m.root.position);
    controls.update();
    this.engaged = true;
  }

  /** Where the rover stands, in terrain coordinates (null while it is not shown). */
  get at(): { x: number; y: number } | null {
    const m = this.model;
    return m?.root.visible ? { x: m.root.position.x + this.origin.x, y: m.root.position.y + this.origin.y } : null;
  }

  /** The chunks under the rover's footprint are refined first: a disc of half its span + 0.5 m. */
  get focus(): Focus {
    const at = this.at;
    return at && this.model ? [{ ...at, r: this.model.span / 2 + 0.5 }] : [];
  }

  get shown(): boolean {
    return Boolean(this.model?.root.visible);
  }

  dispose(): void {
    this.removeModel();
    this.stage.scene.remove(this.locator);
    disposeLocator(this.locator);
  }

  private removeModel(): void {
    if (!this.model) return;
    this.stage.scene.remove(this.model.root);
    this.model.dispose();
    this.model = null;
  }
}

/** ``at`` (the shifted world) in CSS pixels of ``canvas`` through ``camera``, or null outside the frame. */
export function roverOnScreen(at: THREE.Vector3, camera: THREE.Camera, canvas: HTMLCanvasElement): { x: number; y: number } | null {
  const p = at.clone().project(camera);
  if (Math.abs(p.x) > 1 || Math.abs(p.y) > 1 || Math.abs(p.z) > 1) return null;
  const r = canvas.getBoundingClientRect();
  return { x: ((p.x + 1) / 2) * r.width, y: ((1 - p.y) / 2) * r.height };
}
