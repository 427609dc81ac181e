// The executed linkage in the close-up, beside the planned one: the drive selected in the Drives panel,
// at its sample nearest the playback position (state/drives.ts executedPoseAt), drawn over the planned
// drawing about the same body origin as a violet dashed outline (body, rocker, bogie, wheels), so the
// difference of pitch, roll, rocker and bogie reads at a glance; and its angles written beside the
// planned ones ("executed rocker 3.1° (plan 2.9°)").
import type { RoverGeometry } from "../../api/client";
import type { Pose } from "../../state/samples";
import { el } from "../../ui/dom";
import { backView, sideView, type XZ } from "./linkage";

const NS = "http://www.w3.org/2000/svg";
const points = (ps: XZ[]) => ps.map(([x, z]) => `${x.toFixed(3)},${(-z).toFixed(3)}`).join(" ");
const svg = (tag: string, attrs: Record<string, string | number>) => {
  const node = document.createElementNS(NS, tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, String(v));
  return node;
};

/** The executed linkage's outline for the ``kind`` drawing (over the planned one, same frame). */
export function executedParts(g: RoverGeometry, pose: Pose, kind: "side" | "back"): SVGElement[] {
  const r = g.wheel_radius, dash = `${(r / 3).toFixed(3)} ${(r / 5).toFixed(3)}`;
  const shape: { body: XZ[]; wheels: XZ[]; rocker?: XZ[]; bogie?: XZ[] } = kind === "side" ? sideView(g, pose) : backView(g, pose);
  const group = svg("g", { class: "executed", "data-part": "executed", "stroke-dasharray": dash });
  group.append(svg("polygon", { class: "body", points: points(shape.body), "stroke-width": r / 8 }));
  for (const link of [shape.rocker, shape.bogie]) {
    if (link) group.append(svg("polyline", { class: "link", points: points(link), "stroke-width": r / 6 }));
  }
  for (const [x, z] of shape.wheels) group.append(svg("circle", { class: "wheel", cx: x, cy: -z, r, "stroke-width": r / 8 }));
  return [group];
}

/** The executed angles beside the planned ones, one labelled line. */
export function executedLabels(planned: Pose, executed: Pose | null): HTMLElement[] {
  if (!executed) return [];
  const rows: [string, number, number][] = [["pitch", executed.pitch, planned.pitch], ["roll", executed.roll, planned.roll],
    ["rocker", executed.rockerLeft, planned.rockerLeft], ["bogie L", executed.bogieLeft, planned.bogieLeft],
    ["bogie R", executed.bogieRight, planned.bogieRight]];
  return [el("span", { class: "executed-label", "aria-label": "Executed angles" }, "executed (violet): "
    + rows.map(([name, e, p]) => `${name} ${e.toFixed(1)}° (plan ${p.toFixed(1)}°)`).join(", "))];
}
