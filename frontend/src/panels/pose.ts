// The "Pose" region: the rover's pose at the playback position, as numbers.
import type { PlanContext } from "../state/context";
import { poseAt } from "../state/samples";
import { el, Panel } from "../ui/dom";

const ROWS = [
  ["distance", "Distance"], ["pitch", "Pitch"], ["roll", "Roll"], ["tilt", "Tilt"], ["rockerLeft", "Rocker L"],
  ["rockerRight", "Rocker R"], ["bogieLeft", "Bogie L"], ["bogieRight", "Bogie R"], ["clearance", "Clearance"],
  ["solver", "Solver"],
] as const;

/** Which pose solver made the numbers: the plan's, or the small-angle preview of a drag. */
export function solverText(mode: string | undefined, planMode: string | undefined): string {
  if (!mode) return "—";
  const name = mode === "exact" ? "exact" : "small angle";
  return planMode && mode !== planMode ? `${name} (preview while dragging)` : name;
}

export function mountPose(root: HTMLElement, { store, playback }: PlanContext): Panel {
  const values = new Map<string, HTMLElement>();
  const list = el("dl", { class: "pose" }, ...ROWS.flatMap(([key, label]) => {
    const dd = el("dd", { "data-key": key }, "—");
    values.set(key, dd);
    return [el("dt", {}, label), dd];
  }));
  const note = el("p", { class: "pose-note" });
  const section = el("section", { "aria-label": "Pose", class: "card pose-card" }, el("h3", {}, "Pose"), list, note);
  root.append(section);

  const render = () => {
    const s = playback.get().s;
    const columns = store.get().view?.simulation?.samples;
    const pose = columns ? poseAt(columns, s) : null;
    const deg = (v: number | undefined) => (v === undefined ? "—" : `${v.toFixed(2)}°`);
    values.get("distance")!.textContent = columns ? `${s.toFixed(2)} m` : "—";
    values.get("pitch")!.textContent = deg(pose?.pitch);
    values.get("roll")!.textContent = deg(pose?.roll);
    values.get("tilt")!.textContent = deg(pose?.tilt);
    values.get("rockerLeft")!.textContent = deg(pose?.rockerLeft);
    values.get("rockerRight")!.textContent = deg(pose?.rockerRight);
    values.get("bogieLeft")!.textContent = deg(pose?.bogieLeft);
    values.get("bogieRight")!.textContent = deg(pose?.bogieRight);
    values.get("clearance")!.textContent = pose?.clearance == null ? "—" : `${pose.clearance.toFixed(3)} m`;
    const view = store.get().view;
    values.get("solver")!.textContent = solverText(view?.simulation?.summary?.mode, view?.plan.settings.mode);
    note.textContent = !columns ? "no path yet" : !pose ? "no pose here (off the terrain or unreachable)"
      : pose.flags.length ? `limits exceeded: ${pose.flags.join(", ")}` : "";
  };
  const unsubscribeClock = playback.subscribe(render);
  const unsubscribeStore = store.subscribe(render);
  render();
  return { dispose: () => { unsubscribeClock(); unsubscribeStore(); section.remove(); } };
}
