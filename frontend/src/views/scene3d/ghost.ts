// The ghost rover: a second, translucent rover at the executed pose of the drive selected in the
// Drives panel, at the playback position (the executed sample whose distance along the plan is nearest
// the clock's; state/drives.ts executedPoseAt), beside the planned rover. The same model as the
// planned one (rover.ts: body → rockers → bogies → wheels, posed with the signs of design.md §3.6),
// every part in one translucent violet, the executed track's colour on the overhead view. The 3D view's
// element says what it shows: ``data-ghost`` ("shown" or "none") and ``data-ghost-pose`` (x, y, heading).
import * as THREE from "three";
import type { RoverGeometry } from "../../api/client";
import type { PlanContext } from "../../state/context";
import { executedPoseAt } from "../../state/drives";
import { poseAt } from "../../state/samples";
import { RoverModel } from "./rover";
import type { Stage } from "./stage";

const GHOST = 0xe040fb;

export function mountGhost(stage: Stage, origin: THREE.Vector3, { store, playback }: PlanContext, wrap: HTMLElement,
  changed: () => void): () => void {
  const material = new THREE.MeshLambertMaterial({ color: GHOST, transparent: true, opacity: 0.45, depthWrite: false });
  let model: RoverModel | null = null;
  let geometry: RoverGeometry | null = null;
  const build = (g: RoverGeometry | null) => {
    if (g === geometry) return;
    geometry = g;
    if (model) { stage.scene.remove(model.root); model.dispose(); model = null; }
    if (!g) return;
    model = new RoverModel(g);
    model.root.name = "ghost rover";
    model.root.traverse((o) => {
      if (o instanceof THREE.Mesh) { o.material = material; o.renderOrder = 2; } // drawn after the opaque scene
    });
    stage.scene.add(model.root);
  };
  let key = "";
  wrap.dataset.ghost = "none";
  const place = () => {
    const view = store.get().view;
    build(view?.rover ?? null);
    if (!model || !view) return;
    const s = playback.get().s, samples = view.simulation?.samples;
    const d = view.drives;
    const pose = executedPoseAt(d?.detail ?? null, d?.comparison ?? null, s, samples ? poseAt(samples, s) : null);
    model.setPose(pose, origin);
    const now = pose ? `${pose.x.toFixed(3)},${pose.y.toFixed(3)},${pose.heading.toFixed(1)}` : "";
    if (now === key) return;
    key = now;
    wrap.dataset.ghost = pose ? "shown" : "none";
    wrap.dataset.ghostPose = now;
    changed();
  };
  const unsubscribeStore = store.subscribe(place);
  const unsubscribeClock = playback.subscribe(place);
  place();
  return () => {
    unsubscribeStore();
    unsubscribeClock();
    build(null);
    material.dispose();
  };
}
