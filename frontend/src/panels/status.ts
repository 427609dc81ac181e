// "Status": the plan's status badge (Draft / Approved r12 by alice / Sent / Executed) and, for a planner
// on the plan, Approve, Withdraw approval and Send to the rover (docs/approval.md). What to show is
// state/planStatus.ts; a colleague's approval or edit arrives as a plan_status event (state/planWrites.ts).
import { ApiError, type PlanStatus } from "../api/client";
import type { PlanContext } from "../state/context";
import { refusal, roleOnPlan, statusView, withStatus } from "../state/planStatus";
import { el, Panel } from "../ui/dom";

export function mountStatus(root: HTMLElement, { api, store }: PlanContext): Panel {
  const badge = el("span", { class: "status-badge", role: "status", "aria-label": "Plan status" });
  const detail = el("p", { class: "note" });
  const approve = el("button", { type: "button" });
  const withdraw = el("button", { type: "button", class: "secondary" }, "Withdraw approval");
  const send = el("button", { type: "button" });
  const message = el("p", { class: "note", role: "alert" });
  const section = el("section", { "aria-label": "Status", class: "card" }, el("h3", {}, "Status"), badge, detail,
    el("div", { class: "actions" }, approve, withdraw, send), message);
  root.append(section);
  const planId = store.get().view!.plan.id;
  const session = store.get().session;
  let role = session?.role ?? "viewer";
  let busy = false;
  const render = () => {
    const view = store.get().view;
    if (!view) return;
    const shown = statusView(view.plan, view.revision, role);
    badge.textContent = shown.badge;
    badge.dataset.status = shown.status;
    detail.textContent = shown.detail;
    approve.textContent = `Approve revision ${shown.revision}`;
    send.textContent = `Send revision ${shown.revision} to the rover`;
    approve.hidden = !shown.approve;
    withdraw.hidden = !shown.withdraw;
    send.hidden = !shown.send;
    for (const b of [approve, withdraw, send]) b.disabled = busy;
    message.hidden = !message.textContent;
  };
  // A role granted on this plan counts too; the server checks it again on every press.
  void api.members(planId).then((members) => {
    role = roleOnPlan(role, members.find((m) => m.username === session?.username)?.role);
    render();
  }).catch(() => {});
  const act = async (action: "approve" | "withdraw" | "send", call: (revision: number) => Promise<PlanStatus>) => {
    busy = true;
    render();
    try {
      const status = await call(store.get().view!.revision);
      const now = store.get().view;
      if (now) store.view({ plan: withStatus(now.plan, status) });
      message.textContent = "";
    } catch (e) {
      message.textContent = refusal(action, e instanceof ApiError
        ? { code: e.code, message: e.message, current: e.detail.current_revision } : null);
    }
    busy = false;
    render();
  };
  approve.addEventListener("click", () => void act("approve", (r) => api.approve(planId, r)));
  withdraw.addEventListener("click", () => void act("withdraw", () => api.withdrawApproval(planId)));
  send.addEventListener("click", () => void act("send", async (r) => (await api.send(planId, r)).status));
  const unsubscribe = store.subscribe(render);
  render();
  return { dispose: () => { unsubscribe(); section.remove(); } };
}
