// "History": the plan's changes from its event log, newest first (revision, when, who, what), each
// with a link to view that revision read only. Read again whenever the plan's revision moves.
import type { PlanContext } from "../state/context";
import { el, Panel } from "../ui/dom";

export function mountHistory(root: HTMLElement, { api, store }: PlanContext, viewing?: number): Panel {
  const list = el("ol", { class: "rows history", "aria-label": "Changes", reversed: "" });
  const section = el("section", { "aria-label": "History", class: "card" }, el("h3", {}, "History"), list);
  root.append(section);
  const planId = store.get().view!.plan.id;
  let shownRevision = -1;
  let timer: number | undefined;
  const load = async () => {
    const entries = await api.history(planId).catch(() => null);
    if (!entries) return;
    list.replaceChildren(...entries.map((e, i) => {
      const when = new Date(e.created_at).toLocaleString();
      const current = viewing === undefined ? i === 0 : e.revision === viewing;
      const link = el("a", { href: `#/plans/${planId}/revisions/${e.revision}`, "aria-label": `View revision ${e.revision}` },
        "view");
      return el("li", current ? { "aria-current": "true" } : {},
        el("span", { class: "who" }, `r${e.revision}`), ` ${when}, ${e.author ?? "someone"}: ${e.summary} `,
        ...(viewing === undefined && i === 0 ? [] : [link]));
    }));
  };
  // An approval or a send is in the history too, at the same revision: its status is part of what is shown.
  const statusOf = (plan?: { status?: string; approved_revision?: number | null; sent_revision?: number | null }) =>
    `${plan?.status}:${plan?.approved_revision}:${plan?.sent_revision}`;
  let shownStatus = statusOf(store.get().view?.plan);
  const unsubscribe = store.subscribe((state) => {
    const revision = state.view?.revision ?? -1;
    const status = statusOf(state.view?.plan);
    if (revision === shownRevision && status === shownStatus) return;
    shownRevision = revision;
    shownStatus = status;
    window.clearTimeout(timer);
    timer = window.setTimeout(() => void load(), 300); // a burst of changes: one read
  });
  shownRevision = store.get().view?.revision ?? -1;
  void load();
  return { dispose: () => { unsubscribe(); window.clearTimeout(timer); section.remove(); } };
}
