// What the Status panel shows for a plan's status and the user's role on it (docs/approval.md): the
// badge ("Draft", "Approved r12 by alice", "Sent r12", "Executed r12"), a line of detail, and which of
// Approve / Withdraw approval / Send the user may press. Pure: the mount (panels/status.ts) only wires it.
import type { Plan } from "../api/client";

const RANKS = ["viewer", "scientist", "planner", "admin"];

/** The status fields every plan carries (Plan, PlanStatus, a plan_status event's payload.status). */
export type StatusFields = Pick<Plan, "status" | "approved_revision" | "approved_by" | "approved_at"
  | "sent_revision" | "sent_at" | "sent_job_id" | "executed_at">;

const FIELDS = ["status", "approved_revision", "approved_by", "approved_at", "sent_revision", "sent_at", "sent_job_id",
  "executed_at"] as const;

/** ``plan`` with the status of ``status`` (a PlanStatus, or a plan_status event's payload.status): only its
 * status fields, never its revision (a status change makes no revision). */
export function withStatus<P extends StatusFields>(plan: P, status: Partial<StatusFields> | null | undefined): P {
  if (!status) return plan;
  const out = { ...plan };
  for (const k of FIELDS) (out as Record<string, unknown>)[k] = status[k] ?? null;
  return out;
}

export interface StatusView {
  status: string; // draft | approved | sent | executed
  badge: string;
  detail: string;
  revision: number; // what Approve and Send name: the revision shown, which the user reviewed
  approve: boolean;
  withdraw: boolean;
  send: boolean;
}

/** The user's role on the plan: the higher of their global role and the one granted on the plan (if any). */
export function roleOnPlan(globalRole: string, granted: string | null | undefined): string {
  return granted && RANKS.indexOf(granted) > RANKS.indexOf(globalRole) ? granted : globalRole;
}

/** What to show for ``plan``'s status, the newest ``revision`` shown, and the user's ``role`` on the plan. */
export function statusView(plan: StatusFields, revision: number, role: string): StatusView {
  const status = plan.status ?? "draft";
  const planner = RANKS.indexOf(role) >= RANKS.indexOf("planner");
  const sent = plan.sent_revision != null ? `r${plan.sent_revision}` : "";
  const job = plan.sent_job_id != null ? ` as drive job ${plan.sent_job_id}` : "";
  let badge = "Draft";
  let detail = `Revision ${revision} is not approved.`;
  if (status === "approved") {
    badge = `Approved r${plan.approved_revision} by ${plan.approved_by ?? "someone"}`;
    detail = plan.approved_revision === revision ? "Ready to send to the rover; any edit ends the approval."
      : `Revision ${revision} is newer than the approval.`;
  } else if (status === "sent") {
    badge = `Sent ${sent}`;
    detail = `Sent to the rover${job}; an edit starts a new draft.`;
  } else if (status === "executed") {
    badge = `Executed ${sent}`;
    detail = `The rover drove it${job}; its telemetry is stored.`;
  } else if (sent) {
    detail += ` ${sent} was sent${job}${plan.executed_at ? " and executed" : ""}.`;
  }
  return { status, badge, detail, revision, approve: planner && status === "draft",
    withdraw: planner && status === "approved",
    send: planner && status === "approved" && plan.approved_revision === revision };
}

/** Why an approval or a send was refused, in words (``current`` is the plan's revision the server named). */
export function refusal(action: "approve" | "withdraw" | "send", error: { code?: string; message?: string;
  current?: number | null } | null): string {
  const verb = { approve: "Not approved", withdraw: "Not withdrawn", send: "Not sent" }[action];
  if (!error) return `${verb}: the server cannot be reached.`;
  if (error.code === "stale_revision") {
    return `${verb}: the plan changed (it is at revision ${error.current ?? "?"}); review it, then ${action} again.`;
  }
  if (error.code === "forbidden") return `${verb}: this needs the planner role on this plan.`;
  return `${verb}: ${error.message ?? "refused"}`;
}
