// The articulated rover: body, two rockers, two bogies, six wheels, built from the rover geometry
// (docs/design.md §4) and posed from a simulated sample (docs/design.md §3 signs).
import * as THREE from "three";
import type { RoverGeometry } from "../../api/client";
import type { Pose } from "../../state/samples";

const DEG = Math.PI / 180;

interface Side {
  rocker: THREE.Group;
  bogie: THREE.Group;
}

export class RoverModel {
  readonly root = new THREE.Group();
  readonly span: number; // front to rear wheel edge, metres: sets the follow camera's distance
  private sides: { left: Side; right: Side };
  private materials: THREE.Material[] = [];
  private geometries: THREE.BufferGeometry[] = [];

  constructor(private g: RoverGeometry) {
    this.root.name = "rover";
    this.span = g.wheels.front.x - g.wheels.rear.x + 2 * g.wheel_radius;
    const bodyMaterial = this.material(0xd8d2c8);
    const linkMaterial = this.material(0x9a9a9a);
    const wheelMaterial = this.material(0x3b3b3b);
    const b = g.body;
    const body = new THREE.Mesh(this.box(b.x_max - b.x_min, 2 * b.y_half, b.z_top - b.z_bottom), bodyMaterial);
    body.position.set((b.x_max + b.x_min) / 2, 0, (b.z_top + b.z_bottom) / 2);
    body.name = "body";
    this.root.add(body);
    this.sides = {
      left: this.side(1, linkMaterial, wheelMaterial),
      right: this.side(-1, linkMaterial, wheelMaterial),
    };
    this.root.visible = false;
  }

  /** Place and articulate the model; hide it where the solver found no pose. */
  setPose(pose: Pose | null, origin: THREE.Vector3): void {
    this.root.visible = pose !== null;
    if (!pose) return;
    this.root.position.set(pose.x - origin.x, pose.y - origin.y, pose.z - origin.z);
    // Heading is clockwise from north; three.js yaw is counter-clockwise from +x. Nose-up pitch
    // turns +x towards +z, a negative turn about +y; right-side-down roll is positive about +x.
    this.root.rotation.set(pose.roll * DEG, -pose.pitch * DEG, (90 - pose.heading) * DEG, "ZYX");
    // A rocker or bogie angle > 0 lifts the link's forward end: also a negative turn about +y.
    this.sides.left.rocker.rotation.y = -pose.rockerLeft * DEG;
    this.sides.right.rocker.rotation.y = -pose.rockerRight * DEG;
    this.sides.left.bogie.rotation.y = -pose.bogieLeft * DEG;
    this.sides.right.bogie.rotation.y = -pose.bogieRight * DEG;
  }

  dispose(): void {
    for (const m of this.materials) m.dispose();
    for (const g of this.geometries) g.dispose();
  }

  /** One side's linkage; ``sign`` is +1 on the left, −1 on the right (y mirrored). */
  private side(sign: number, linkMaterial: THREE.Material, wheelMaterial: THREE.Material): Side {
    const g = this.g;
    const w = g.wheels;
    const pivotY = sign * g.rocker_pivot_y;
    const rocker = new THREE.Group();
    rocker.name = sign > 0 ? "rocker_left" : "rocker_right";
    rocker.position.set(0, pivotY, 0); // the differential axis is the body origin
    this.root.add(rocker);
    const bogie = new THREE.Group();
    bogie.name = sign > 0 ? "bogie_left" : "bogie_right";
    bogie.position.set(g.bogie_pivot.x, 0, g.bogie_pivot.z);
    rocker.add(bogie);
    // The rocker carries one wheel directly and the bogie the other two (docs/design.md §4).
    const own = g.bogie_carries === "middle_rear" ? w.front : w.rear;
    const carried = g.bogie_carries === "middle_rear" ? [w.middle, w.rear] : [w.front, w.middle];
    const thick = Math.max(g.wheel_radius * 0.18, 0.01);
    rocker.add(this.link(0, 0, own.x, own.z, thick, linkMaterial));
    rocker.add(this.link(0, 0, g.bogie_pivot.x, g.bogie_pivot.z, thick, linkMaterial));
    rocker.add(this.wheel(own.x, sign * own.y - pivotY, own.z, wheelMaterial, linkMaterial, thick));
    for (const a of carried) {
      const dx = a.x - g.bogie_pivot.x, dz = a.z - g.bogie_pivot.z;
      bogie.add(this.link(0, 0, dx, dz, thick, linkMaterial));
      bogie.add(this.wheel(dx, sign * a.y - pivotY, dz, wheelMaterial, linkMaterial, thick));
    }
    return { rocker, bogie };
  }

  /** A straight bar in the link's x–z plane from (x0, z0) to (x1, z1). */
  private link(x0: number, z0: number, x1: number, z1: number, thick: number, m: THREE.Material): THREE.Mesh {
    const length = Math.hypot(x1 - x0, z1 - z0);
    const bar = new THREE.Mesh(this.box(length, thick, thick), m);
    bar.position.set((x0 + x1) / 2, 0, (z0 + z1) / 2);
    bar.rotation.y = -Math.atan2(z1 - z0, x1 - x0);
    return bar;
  }

  /** A wheel at (x, z) of its link, offset ``dy`` sideways from the link, with its axle stub. */
  private wheel(x: number, dy: number, z: number, wm: THREE.Material, lm: THREE.Material, thick: number): THREE.Group {
    const g = this.g;
    const group = new THREE.Group();
    group.position.set(x, 0, z);
    const tyre = new THREE.Mesh(this.geometry(new THREE.CylinderGeometry(g.wheel_radius, g.wheel_radius,
      g.wheel_width, 24)), wm); // a cylinder's axis is +y, the wheel's axle direction
    tyre.position.y = dy;
    tyre.name = "wheel";
    group.add(tyre);
    if (Math.abs(dy) > 1e-6) {
      const stub = new THREE.Mesh(this.box(thick, Math.abs(dy), thick), lm);
      stub.position.y = dy / 2;
      group.add(stub);
    }
    return group;
  }

  private box(x: number, y: number, z: number): THREE.BufferGeometry {
    return this.geometry(new THREE.BoxGeometry(x, y, z));
  }

  private geometry<T extends THREE.BufferGeometry>(g: T): T {
    this.geometries.push(g);
    return g;
  }

  private material(color: number): THREE.Material {
    const m = new THREE.MeshLambertMaterial({ color });
    this.materials.push(m);
    return m;
  }
}
