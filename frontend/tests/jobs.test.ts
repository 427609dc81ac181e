import { afterEach, describe, expect, it, vi } from "vitest";
import type { Api, JobOut } from "../src/api/client";
import { JobEnded, PlanJobs } from "../src/state/jobs";

const job = (state: string, progress = 0, result: unknown = null) =>
  ({ id: 7, kind: "repair", state, progress, result }) as unknown as JobOut;

/** A server whose job stays where the test puts it. */
function fakeApi(now: () => JobOut) {
  return { startJob: vi.fn(async () => job("queued")), job: vi.fn(async () => now()),
    cancelJob: vi.fn(async () => job("cancelled")) } as unknown as Api;
}

afterEach(() => { vi.useRealTimers(); });

describe("PlanJobs", () => {
  it("resolves with the result once the socket says done, telling each change on the way", async () => {
    const jobs = new PlanJobs(fakeApi(() => job("running", 0.5)));
    const seen: string[] = [];
    const result = jobs.run({ kind: "repair", plan_id: 1, keep_waypoints: false }, (j) => seen.push(`${j.state} ${j.progress}`));
    await Promise.resolve();
    await Promise.resolve();
    jobs.apply(job("running", 0.4));
    jobs.apply(job("done", 1, { ok: true }));
    await expect(result).resolves.toEqual({ ok: true });
    expect(seen).toEqual(["queued 0", "running 0.4", "done 1"]);
    jobs.apply(job("running", 0.9)); // after the end: nobody waits for it
  });

  it("polls when the socket says nothing, and rejects a cancelled job with JobEnded", async () => {
    vi.useFakeTimers();
    let state = job("running", 0.2);
    const api = fakeApi(() => state);
    const jobs = new PlanJobs(api);
    const result = jobs.run({ kind: "detect", plan_id: 1 }, () => {});
    const rejected = expect(result).rejects.toBeInstanceOf(JobEnded);
    await vi.advanceTimersByTimeAsync(2100);
    expect(api.job).toHaveBeenCalledWith(7);
    state = job("cancelled");
    await vi.advanceTimersByTimeAsync(2100);
    await rejected;
  });
});
