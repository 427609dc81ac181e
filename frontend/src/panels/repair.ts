// "Route repair": ask for a safe route between the same start and goal; it is drawn as a ghost
// path and becomes the plan's waypoints only when accepted (one undoable command). The search runs
// as a job on the server (a big area takes long): a progress bar and Cancel while it runs.
import { ApiError, type Proposal } from "../api/client";
import { editWaypoints } from "../state/commands";
import type { PlanContext } from "../state/context";
import { JobEnded } from "../state/jobs";
import { el, jobProgress, Panel } from "../ui/dom";

export function mountRepair(root: HTMLElement, ctx: PlanContext): Panel {
  const { store, history } = ctx;
  const keep = el("input", { type: "checkbox", id: "repair-keep" });
  const propose = el("button", { type: "button" }, "Propose a safe route");
  const accept = el("button", { type: "button" }, "Accept route");
  const discard = el("button", { type: "button", class: "secondary" }, "Discard");
  const status = el("p", { role: "status" });
  const progress = jobProgress("Route search progress", (id) => void ctx.jobs.cancel(id));
  const section = el("section", { "aria-label": "Route repair", class: "card" }, el("h3", {}, "Route repair"),
    el("label", { class: "check" }, keep, " Keep intermediate waypoints"), el("div", { class: "buttons" }, propose),
    progress.row, status, el("div", { class: "buttons" }, accept, discard));
  root.append(section);

  propose.addEventListener("click", async () => {
    const view = store.get().view;
    if (!view) return;
    propose.disabled = true;
    status.textContent = "Searching for a safe route…";
    try {
      const proposal = await ctx.jobs.run({ kind: "repair", plan_id: view.plan.id, keep_waypoints: keep.checked },
        (job) => progress.show(job)) as Proposal;
      store.view({ proposal });
    } catch (e) {
      store.view({ proposal: null });
      status.textContent = e instanceof JobEnded ? (e.job.state === "cancelled" ? "Search cancelled." : e.message)
        : e instanceof ApiError ? e.message : "the server cannot be reached";
    } finally {
      progress.show(null);
      propose.disabled = false;
    }
  });
  accept.addEventListener("click", () => {
    const proposal = store.get().view?.proposal;
    if (!proposal?.ok) return;
    store.view({ proposal: null });
    void history.run(editWaypoints(ctx, () => proposal.waypoints));
  });
  discard.addEventListener("click", () => store.view({ proposal: null }));

  let shown: unknown;
  const render = () => {
    const proposal = store.get().view?.proposal ?? null;
    if (proposal === shown) return;
    shown = proposal;
    accept.hidden = discard.hidden = !proposal;
    accept.disabled = !proposal?.ok;
    if (!proposal) { if (status.textContent?.startsWith("Proposed") || status.textContent?.startsWith("no safe")) status.textContent = ""; return; }
    if (proposal.ok) {
      const was = proposal.original_length_m, now = proposal.length_m;
      status.textContent = `Proposed: ${proposal.waypoints.length} waypoints, ${now?.toFixed(1)} m` +
        (was ? ` (the current path is ${was.toFixed(1)} m)` : "") + ", safe and within limits. Shown dashed on the map.";
    } else {
      const at = proposal.blocked_at;
      status.textContent = `${proposal.message}.` + (at ? ` Blocked near (${at.x.toFixed(1)}, ${at.y.toFixed(1)}), marked on the map.` : "");
    }
  };
  render();
  const unsubscribe = store.subscribe(render);
  return { dispose: () => { unsubscribe(); section.remove(); } };
}
