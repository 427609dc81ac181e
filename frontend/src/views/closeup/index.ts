// The "Rover close-up": the articulated rover at the playback position, big, from its left side and
// from behind, over the ground profile under its wheels, with the pitch, roll, rocker and bogie
// angles labelled; a label whose limit the pose exceeds is red. An inset over the 3D view (same
// clock, same store), drawn as SVG: it is a diagram, so it needs no WebGL. It can be folded away to
// its button, for the part of the scene it covers (and the frames it costs the 3D view). It sits in
// the lower left, or the lower right while the rover is drawn under the left (placement.ts: the 3D
// view tells where the rover is with a "wits:rover-on-screen" event, in client pixels).
import type { RoverGeometry } from "../../api/client";
import type { PlanContext } from "../../state/context";
import { type Pose, poseAt } from "../../state/samples";
import { el, Panel } from "../../ui/dom";
import { backView, groundAt, LIMIT_OF, sideView, type XZ } from "./linkage";
import { executedLabels, executedParts } from "./executed";
import { insetSide, type Side, startsFolded } from "./placement";
import { executedPoseAt } from "../../state/drives";

const NS = "http://www.w3.org/2000/svg";
const svg = (tag: string, attrs: Record<string, string | number>, ...children: Node[]) => {
  const node = document.createElementNS(NS, tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, String(v));
  node.append(...children);
  return node;
};
const line = (points: XZ[]) => points.map(([x, z]) => `${x.toFixed(3)},${(-z).toFixed(3)}`).join(" ");

export function mountCloseup(root: HTMLElement, { store, playback }: PlanContext): Panel {
  const side = svg("svg", { role: "img", "aria-label": "The rover from its left side" });
  const back = svg("svg", { role: "img", "aria-label": "The rover from behind" });
  const labels = el("p", { class: "closeup-labels" });
  const body = el("div", { class: "closeup-body", id: "closeup-body" },
    side as unknown as HTMLElement, back as unknown as HTMLElement, labels);
  const fold = el("button", { type: "button", class: "secondary closeup-fold", "aria-expanded": "true",
    "aria-controls": "closeup-body" }, "Hide close-up");
  const section = el("section", { class: "closeup", "aria-label": "Rover close-up", "data-testid": "rover-closeup" },
    fold, body);
  root.append(section);
  let corner: Side = "left";
  let rover: { x: number; y: number } | null = null;
  const place = () => {
    if (section.hidden) return;
    const b = section.getBoundingClientRect(), v = root.getBoundingClientRect();
    const next = insetSide(corner, b, v, rover);
    if (next !== corner) { corner = next; section.classList.toggle("right", corner === "right"); }
  };
  const onRover = (e: Event) => {
    const at = (e as CustomEvent<{ x: number; y: number } | null>).detail;
    const canvas = (e.target as HTMLElement).querySelector("canvas")?.getBoundingClientRect();
    rover = at && canvas ? { x: canvas.left + at.x, y: canvas.top + at.y } : null;
    place();
  };
  root.addEventListener("wits:rover-on-screen", onRover);
  const setOpen = (open: boolean) => {
    fold.setAttribute("aria-expanded", String(open));
    fold.textContent = open ? "Hide close-up" : "Show close-up";
    body.hidden = !open;
  };
  // In a low 3D view (1280 x 720) the inset would cover half of it, the path with it: it starts folded.
  let chosen = false;
  fold.addEventListener("click", () => {
    chosen = true;
    setOpen(body.hidden);
    if (!body.hidden) render();
    place();
  });

  const render = () => {
    const view = store.get().view;
    const columns = view?.simulation?.samples;
    const pose = columns ? poseAt(columns, playback.get().s) : null;
    section.hidden = !pose || !view?.rover;
    if (!section.hidden && !chosen) { chosen = true; setOpen(!startsFolded(root.clientHeight)); }
    if (!pose || !view?.rover || body.hidden) return; // folded: nothing to draw
    const g = view.rover;
    // The ground under the left wheels along the heading, and across under the middle axles (seen from
    // behind, the drawing's u runs to the right: the rover's left is at negative u).
    const ground = (u: number, left: number) => groundAt(view.heights, pose, u, left);
    draw(side, g, sideView(g, pose), (u) => ground(u, g.wheels.front.y), "side");
    draw(back, g, backView(g, pose), (u) => ground(0, -u), "back");
    const d = view.drives, executed = executedPoseAt(d?.detail ?? null, d?.comparison ?? null, pose.s, pose);
    if (executed) { side.append(...executedParts(g, executed, "side")); back.append(...executedParts(g, executed, "back")); }
    labels.replaceChildren(...label(pose), ...executedLabels(pose, executed));
    place();
  };
  const unsubscribeStore = store.subscribe(render);
  const unsubscribeClock = playback.subscribe(render);
  render();
  return { dispose: () => { unsubscribeStore(); unsubscribeClock(); root.removeEventListener("wits:rover-on-screen", onRover);
    section.remove(); } };
}

/** One drawing: the ground profile, then the body, links and wheels, fitted to the rover's size. */
function draw(target: SVGElement, g: RoverGeometry, shape: { body: XZ[]; wheels: XZ[]; rocker?: XZ[]; bogie?: XZ[] },
  groundAt: (u: number) => number | null, kind: "side" | "back"): void {
  const r = g.wheel_radius;
  const span = kind === "side" ? Math.max(-g.wheels.rear.x, g.wheels.front.x) + 2 * r
    : Math.max(g.wheels.middle.y, g.body.y_half) + 2 * r;
  const top = g.body.z_top + 0.4, bottom = Math.min(...shape.wheels.map(([, z]) => z)) - 2 * r;
  target.setAttribute("viewBox", `${-span} ${-top} ${2 * span} ${top - bottom}`);
  const profile: XZ[] = [];
  for (let i = 0; i <= 60; i++) {
    const u = -span + (2 * span * i) / 60, z = groundAt(u);
    if (z !== null) profile.push([u, z]);
  }
  const parts: Node[] = [];
  if (profile.length > 1) {
    parts.push(svg("polygon", { class: "ground", points: line([...profile, [span, bottom], [-span, bottom]]) }));
  }
  parts.push(svg("polygon", { class: "body", points: line(shape.body), "data-part": "body" }));
  for (const link of [shape.rocker, shape.bogie]) {
    if (link) parts.push(svg("polyline", { class: "link", points: line(link), "stroke-width": r / 4 }));
  }
  for (const [x, z] of shape.wheels) parts.push(svg("circle", { class: "wheel", cx: x, cy: -z, r, "stroke-width": r / 6 }));
  target.replaceChildren(...parts);
}

/** The labelled angles; red where the pose exceeds the limit behind them. */
function label(pose: Pose): HTMLElement[] {
  const rows: [string, string, number][] = [["pitch", "pitch", pose.pitch], ["roll", "roll", pose.roll],
    ["rocker", "rocker", pose.rockerLeft], ["bogie", "bogie L", pose.bogieLeft], ["bogie", "bogie R", pose.bogieRight]];
  return rows.map(([limit, name, value]) => el("span", {
    class: pose.flags.includes(LIMIT_OF[limit]) ? "over-limit" : "",
  }, `${name} ${value.toFixed(1)}°`));
}
