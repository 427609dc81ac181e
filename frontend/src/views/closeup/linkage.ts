// The rover's linkage at a pose, as two drawings (pure: tested alone): from its left side (forward to
// the right, up) and from behind (its left on the left, up), in metres about the body origin, which
// sits at the pose's height. docs/design.md §3 and §5: the rocker turns about the origin (its forward
// end rises for a positive angle), the bogie about its pivot on the rocker, the body by its pitch
// (nose up) and roll (right side down).
import type { Heights, RoverGeometry } from "../../api/client";
import { heightAt } from "../../state/heights";
import type { Pose } from "../../state/samples";

export type XZ = [number, number];

export interface SideView {
  body: XZ[]; // the body's outline, four corners
  rocker: XZ[]; // the rocker's wheel axle - origin - bogie pivot
  bogie: XZ[]; // its two axles, through the bogie pivot
  wheels: XZ[]; // front, middle, rear axle centres
}

export interface BackView {
  body: XZ[];
  wheels: XZ[]; // left, right (the middle axles)
}

const rad = (deg: number) => (deg * Math.PI) / 180;
const turn = ([x, z]: XZ, deg: number, about: XZ = [0, 0]): XZ => {
  const c = Math.cos(rad(deg)), s = Math.sin(rad(deg));
  const dx = x - about[0], dz = z - about[1];
  return [about[0] + dx * c - dz * s, about[1] + dx * s + dz * c];
};

/** The left side's linkage at ``pose``: the body pitched, the rocker and bogie at their angles. */
export function sideView(g: RoverGeometry, pose: Pose): SideView {
  const w = g.wheels;
  const onBogie = g.bogie_carries === "middle_rear" ? [w.middle, w.rear] : [w.front, w.middle];
  const onRocker = g.bogie_carries === "middle_rear" ? w.front : w.rear;
  const pivot: XZ = [g.bogie_pivot.x, g.bogie_pivot.z];
  // In the body frame: the bogie turned on the rocker, then both with the rocker.
  const bogieAxles = onBogie.map((a) => turn(turn([a.x, a.z], pose.bogieLeft, pivot), pose.rockerLeft));
  const rockerAxle = turn([onRocker.x, onRocker.z], pose.rockerLeft);
  const bogiePivot = turn(pivot, pose.rockerLeft);
  const b = g.body;
  const bodyFrame = {
    body: [[b.x_min, b.z_bottom], [b.x_max, b.z_bottom], [b.x_max, b.z_top], [b.x_min, b.z_top]] as XZ[],
    rocker: [rockerAxle, [0, 0] as XZ, bogiePivot],
    bogie: bogieAxles,
    wheels: g.bogie_carries === "middle_rear" ? [rockerAxle, ...bogieAxles] : [...bogieAxles, rockerAxle],
  };
  const pitched = (points: XZ[]) => points.map((p) => turn(p, pose.pitch));
  return { body: pitched(bodyFrame.body), rocker: pitched(bodyFrame.rocker), bogie: pitched(bodyFrame.bogie),
    wheels: pitched(bodyFrame.wheels) };
}

/** From behind: the body rolled (right side down for a positive roll), the middle axles on each side. */
export function backView(g: RoverGeometry, pose: Pose): BackView {
  const b = g.body, m = g.wheels.middle;
  // Seen from behind, the rover's left is on the left: lateral coordinate = -y (left y > 0).
  const rolled = (points: XZ[]) => points.map((p) => turn(p, -pose.roll)); // counter-clockwise lifts the right
  return {
    body: rolled([[-b.y_half, b.z_bottom], [b.y_half, b.z_bottom], [b.y_half, b.z_top], [-b.y_half, b.z_top]]),
    wheels: rolled([[-m.y, m.z], [m.y, m.z]]),
  };
}

/** The limit flags that concern each label, so an exceeded angle is shown red. */
export const LIMIT_OF: Record<string, string> = { pitch: "tilt", roll: "tilt", rocker: "rocker", bogie: "bogie",
  clearance: "clearance" };

/**
 * The terrain's height relative to the pose, ``forward`` metres along the heading and ``left`` metres to
 * the rover's left (docs/design.md §3: x east, y north, the heading clockwise from north, so the left
 * of a forward (sin h, cos h) is (-cos h, sin h)); null off the terrain.
 */
export function groundAt(heights: Heights | null, pose: Pose, forward: number, left: number): number | null {
  const h = rad(pose.heading);
  const fx = Math.sin(h), fy = Math.cos(h);
  const z = heightAt(heights, pose.x + fx * forward - fy * left, pose.y + fy * forward + fx * left);
  return z === null ? null : z - pose.z;
}
