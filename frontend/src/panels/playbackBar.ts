// Playback controls: Play/Pause, the "Playback position" slider and the speed. They drive the one
// playback clock; the clock's length follows the plan's simulated path.
import type { PlanContext } from "../state/context";
import { SPEEDS } from "../state/playback";
import { el, Panel } from "../ui/dom";

export function mountPlaybackBar(root: HTMLElement, { store, playback }: PlanContext): Panel {
  const play = el("button", { type: "button" }, "Play");
  const pause = el("button", { type: "button", class: "secondary" }, "Pause");
  const slider = el("input", { type: "range", min: "0", max: "0", step: "0.01", value: "0",
    "aria-label": "Playback position" });
  const at = el("output", { "aria-label": "Distance along the path" }, "0.0 m");
  const speed = el("select", { "aria-label": "Playback speed" },
    ...SPEEDS.map((v) => el("option", { value: String(v) }, `${v} m/s`)));
  speed.value = String(playback.get().speed);
  const bar = el("div", { class: "playback", role: "group", "aria-label": "Playback" }, play, pause, slider, at, speed);
  root.append(bar);

  play.addEventListener("click", () => playback.play());
  pause.addEventListener("click", () => playback.pause());
  slider.addEventListener("input", () => playback.seek(Number(slider.value)));
  speed.addEventListener("change", () => playback.setSpeed(Number(speed.value)));

  const render = () => {
    const p = playback.get();
    slider.max = String(p.length);
    slider.value = String(p.s);
    slider.setAttribute("aria-valuetext", `${p.s.toFixed(1)} of ${p.length.toFixed(1)} m`);
    at.textContent = `${p.s.toFixed(1)} / ${p.length.toFixed(1)} m`;
    play.disabled = p.playing || p.length <= 0;
    pause.disabled = !p.playing;
  };
  let length: number | undefined;
  const follow = () => {
    const summary = store.get().view?.simulation?.summary;
    const next = summary ? summary.length_m : 0;
    if (next !== length) { length = next; playback.setLength(next); }
  };
  const unsubscribeClock = playback.subscribe(render);
  const unsubscribeStore = store.subscribe(follow);
  follow();
  render();
  return { dispose: () => { unsubscribeClock(); unsubscribeStore(); bar.remove(); } };
}
