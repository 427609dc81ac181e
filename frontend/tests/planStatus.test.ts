import { describe, expect, it, vi } from "vitest";
import type { Api, Plan } from "../src/api/client";
import type { PlanEvent } from "../src/api/live";
import type { PlanContext } from "../src/state/context";
import { refusal, roleOnPlan, statusView, withStatus } from "../src/state/planStatus";
import { applyEvent } from "../src/state/planWrites";
import { type PlanView, Store } from "../src/state/store";

const draft = { status: "draft", approved_revision: null, approved_by: null, approved_at: null, sent_revision: null,
  sent_at: null, sent_job_id: null, executed_at: null } as const;
const approved = { ...draft, status: "approved", approved_revision: 12, approved_by: "alice", approved_at: "t" } as const;

describe("statusView: the badge and the buttons", () => {
  it("a draft offers a planner the approval of the revision shown, and nothing else", () => {
    const v = statusView(draft, 12, "planner");
    expect([v.badge, v.approve, v.withdraw, v.send, v.revision]).toEqual(["Draft", true, false, false, 12]);
    expect(v.detail).toBe("Revision 12 is not approved.");
  });

  it("an approval of the revision shown can be withdrawn or sent", () => {
    const v = statusView(approved, 12, "planner");
    expect([v.badge, v.approve, v.withdraw, v.send]).toEqual(["Approved r12 by alice", false, true, true]);
  });

  it("an approval of an older revision than the one shown is not sent (the edit's event is on its way)", () => {
    const v = statusView(approved, 13, "admin");
    expect([v.send, v.withdraw, v.detail]).toEqual([false, true, "Revision 13 is newer than the approval."]);
  });

  it("viewers and scientists see the status and no button", () => {
    for (const role of ["viewer", "scientist"]) {
      for (const status of [draft, approved]) {
        const v = statusView(status, 12, role);
        expect([v.approve, v.withdraw, v.send]).toEqual([false, false, false]);
      }
    }
    expect(statusView(approved, 12, "viewer").badge).toBe("Approved r12 by alice");
  });

  it("sent and executed name the revision and the drive job; a draft after a send says what was sent", () => {
    const sent = { ...approved, status: "sent", sent_revision: 12, sent_job_id: 7 } as const;
    expect(statusView(sent, 12, "planner")).toMatchObject({ badge: "Sent r12", approve: false, withdraw: false,
      send: false, detail: "Sent to the rover as drive job 7; an edit starts a new draft." });
    expect(statusView({ ...sent, status: "executed", executed_at: "t" }, 12, "planner").badge).toBe("Executed r12");
    const edited = { ...draft, sent_revision: 12, sent_job_id: 7, executed_at: "t" };
    expect(statusView(edited, 13, "planner").detail).toBe("Revision 13 is not approved. r12 was sent as drive job 7 and executed.");
  });
});

describe("roles and refusals", () => {
  it("a role granted on the plan counts only when it is higher than the global one", () => {
    expect([roleOnPlan("viewer", "planner"), roleOnPlan("admin", "viewer"), roleOnPlan("scientist", null)])
      .toEqual(["planner", "admin", "scientist"]);
  });

  it("a stale approval names the plan's revision now", () => {
    expect(refusal("approve", { code: "stale_revision", message: "m", current: 13 }))
      .toBe("Not approved: the plan changed (it is at revision 13); review it, then approve again.");
    expect(refusal("send", null)).toBe("Not sent: the server cannot be reached.");
    expect(refusal("send", { code: "wrong_status", message: "plan 3 is draft: only an approved revision can be sent" }))
      .toBe("Not sent: plan 3 is draft: only an approved revision can be sent");
  });
});

describe("a plan_status event", () => {
  it("changes the plan's status fields and nothing else: not its revision, and no request is made", async () => {
    const plan = { id: 3, name: "p", revision: 12, ...draft } as unknown as Plan;
    const store = new Store();
    store.set({ view: { plan, revision: 12, hazards: [], waypoints: [] } as unknown as PlanView });
    const api = { plan: vi.fn(), hazards: vi.fn(), simulation: vi.fn() } as unknown as Api;
    const event = { event_id: 9, plan_id: 3, revision: 12, kind: "plan_status", author: "alice", created_at: "t",
      payload: { change: "approved", status: { ...approved, plan_id: 3, revision: 99, sendable: true } } } as PlanEvent;
    await applyEvent({ api, store } as unknown as PlanContext, event);
    const view = store.get().view!;
    expect([view.plan.status, view.plan.approved_by, view.plan.revision, view.revision]).toEqual(["approved", "alice", 12, 12]);
    expect(api.plan).not.toHaveBeenCalled();
    expect(api.hazards).not.toHaveBeenCalled();
    expect(withStatus(view.plan, { ...draft })).toMatchObject({ status: "draft", approved_by: null, revision: 12 });
  });
});
