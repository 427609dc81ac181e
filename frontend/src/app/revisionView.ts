// A past revision of a plan, read only: the overhead and 3D views, playback, pose, plots and the path
// check of the plan as it was (GET /api/plans/{id}/revisions/{n}), the History to step through the
// others, and for a planner "Restore this revision". Nothing here edits, and nothing follows the
// live stream: a revision never changes.
import { ApiError } from "../api/client";
import { mountHistory } from "../panels/history";
import { Conflicts } from "../state/conflicts";
import type { AppContext, PlanContext } from "../state/context";
import { History } from "../state/history";
import { Playback } from "../state/playback";
import { PlanJobs } from "../state/jobs";
import { Presence } from "../state/presence";
import { WrittenVersions } from "../state/written";
import { el, type Panel } from "../ui/dom";
import { mountPlanPage, showState } from "./planPage";

export async function mountRevisionView(root: HTMLElement, app: AppContext, planId: number, revision: number): Promise<Panel> {
  const { api, store } = app;
  await showState(app, await api.planAt(planId, revision), true);
  const ctx: PlanContext = { api, store, history: new History(), playback: new Playback(), conflicts: new Conflicts(),
    written: new WrittenVersions(), presence: new Presence(), jobs: new PlanJobs(api) };
  const page = mountPlanPage(root, ctx, `${store.get().view!.plan.name}: revision ${revision}`);
  const restore = el("button", { type: "button" }, "Restore this revision");
  const status = el("span", { role: "status" });
  const banner = el("div", { class: "toolbar", role: "toolbar", "aria-label": "Past revision" },
    el("a", { href: `#/plans/${planId}` }, "Back to the current plan"), restore, status);
  page.head.append(el("p", { class: "note" }, `Revision ${revision}, read only.`), banner);
  restore.addEventListener("click", async () => {
    restore.disabled = true;
    try {
      // Based on the plan as it is now: restoring is a deliberate replacement of whatever it holds.
      const now = await api.plan(planId);
      await api.restore(planId, revision, now.revision);
      location.hash = `#/plans/${planId}`;
    } catch (e) {
      status.textContent = e instanceof ApiError ? `Not restored: ${e.message}` : "Not restored: the server cannot be reached";
      restore.disabled = false;
    }
  });
  const panels = [mountHistory(page.side, ctx, revision)];
  return {
    dispose: () => {
      for (const p of panels) p.dispose();
      ctx.playback.dispose();
      page.dispose();
    },
  };
}
