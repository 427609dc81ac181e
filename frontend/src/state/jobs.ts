// The open plan's jobs (docs/design.md §8.7): long work such as detection or repair on a big area runs on
// the server in the background. ``run`` starts one and resolves with its result when it is done; its
// progress arrives on the plan's event socket ({type: "job"}, api/live.ts), with a poll every
// POLL_MS in case a message is missed. Panels show it with a progress bar and a Cancel button.
import { type Api, ENDED, type JobOut } from "../api/client";

const POLL_MS = 2000;

/** A job that did not end done: ``job`` says how (cancelled, or failed with its error). */
export class JobEnded extends Error {
  constructor(readonly job: JobOut) {
    super(job.state === "cancelled" ? "cancelled" : job.error ?? `job ${job.state}`);
  }
}

type Listener = (job: JobOut) => void;

export class PlanJobs {
  private waiting = new Map<number, { resolve: (job: JobOut) => void; listener: Listener; timer: ReturnType<typeof setInterval> }>();

  constructor(private api: Api) {}

  /** Start ``body`` and resolve with its result once done (``onProgress`` at each change); JobEnded otherwise. */
  async run(body: Parameters<Api["startJob"]>[0], onProgress: Listener): Promise<unknown> {
    const started = await this.api.startJob(body);
    onProgress(started);
    const ended = ENDED.includes(started.state) ? started : await this.until(started.id, onProgress);
    if (ended.state !== "done") throw new JobEnded(ended);
    return ended.result;
  }

  /** Follow a job started elsewhere (a drive sent by the Status panel): ``onProgress`` at each change,
   * resolved with the job once it ends (however it ends). */
  async follow(id: number, onProgress: Listener): Promise<JobOut> {
    const now = await this.api.job(id);
    onProgress(now);
    if (ENDED.includes(now.state) || this.waiting.has(id)) return now;
    return this.until(id, onProgress);
  }

  /** The job once it ends: told by the plan's socket (``apply``) or, between, found by polling. */
  private until(id: number, onProgress: Listener): Promise<JobOut> {
    return new Promise<JobOut>((resolve) => {
      const poll = () => void this.api.job(id).then((j) => this.apply(j)).catch(() => {});
      this.waiting.set(id, { resolve, listener: onProgress, timer: setInterval(poll, POLL_MS) });
    });
  }

  /** Cancel a job: a queued one ends at once, a running one at its next step. */
  cancel(id: number): Promise<void> {
    return this.api.cancelJob(id).then((j) => this.apply(j));
  }

  /** A job's state, from the socket or a poll. */
  apply(job: JobOut): void {
    const w = this.waiting.get(job.id);
    if (!w) return;
    w.listener(job);
    if (ENDED.includes(job.state)) {
      clearInterval(w.timer);
      this.waiting.delete(job.id);
      w.resolve(job);
    }
  }

  dispose(): void {
    for (const w of this.waiting.values()) clearInterval(w.timer);
    this.waiting.clear();
  }
}
