// "On this plan": who else has the plan open now, with their role on it and what they are doing
// (pointing, selecting, dragging), faded once idle. From the plan's presence (state/presence.ts).
import type { PlanContext } from "../state/context";
import { IDLE_MS, type Colleague } from "../state/presence";
import { el, Panel } from "../ui/dom";

/** What a colleague is doing, in words (also what screen readers and tests read). */
export function activity(m: Colleague, now: number): string {
  if (m.dragging?.kind === "waypoint") return `dragging the route (${m.dragging.waypoints?.length ?? 0} waypoints)`;
  if (m.dragging?.kind === "hazard") return `dragging hazard ${m.dragging.id}`;
  if (m.selected?.kind === "hazard") return `editing hazard ${m.selected.id}`;
  if (now - m.heard > IDLE_MS) return "idle";
  if (m.pointer) return `pointing at ${m.pointer[0].toFixed(1)}, ${m.pointer[1].toFixed(1)}`;
  return "looking";
}

export function mountPeople(root: HTMLElement, ctx: PlanContext): Panel {
  const list = el("ul", { class: "rows people", "aria-label": "People on this plan" });
  const section = el("section", { "aria-label": "On this plan", class: "card" }, el("h3", {}, "On this plan"), list);
  root.append(section);
  const render = () => {
    const now = Date.now();
    const session = ctx.store.get().session;
    const me = el("li", {}, `${session?.username ?? "you"} (you)`);
    list.replaceChildren(me, ...ctx.presence.members.map((m) => el("li", { class: now - m.heard > IDLE_MS ? "idle" : "" },
      el("span", { class: "who" }, `${m.user} (${m.role})`), ` — ${activity(m, now)}`)));
  };
  const unsubscribe = ctx.presence.subscribe(render);
  const tick = window.setInterval(render, 2000);
  render();
  return { dispose: () => { unsubscribe(); window.clearInterval(tick); section.remove(); } };
}
