// The one playback clock: the rover's distance along the path. Every view that shows "where the
// rover is" (3D scene, overhead marker, pose readout, plots) follows this clock and nothing else.
// It lives beside the store rather than in it because it moves 60 times a second while playing,
// and the store's subscribers (forms, lists) should not re-render that often.

export interface PlaybackState {
  s: number; // metres along the path
  length: number; // metres; 0 when there is no path
  playing: boolean;
  speed: number; // metres of path per second of playback
}

type Listener = (state: PlaybackState, reason: "seek" | "tick" | "state") => void;
type Schedule = (callback: (now: number) => void) => number;
type Cancel = (handle: number) => void;

export const SPEEDS = [0.5, 1, 2, 5, 10, 20] as const;

export class Playback {
  private state: PlaybackState = { s: 0, length: 0, playing: false, speed: 2 };
  private listeners = new Set<Listener>();
  private handle: number | null = null;
  private last: number | null = null;

  constructor(
    private schedule: Schedule = (cb) => requestAnimationFrame(cb),
    private cancel: Cancel = (h) => cancelAnimationFrame(h),
  ) {}

  get(): PlaybackState {
    return this.state;
  }

  subscribe(listener: Listener): () => void {
    this.listeners.add(listener);
    return () => this.listeners.delete(listener);
  }

  /** Move to distance ``s`` (clamped to the path). */
  seek(s: number): void {
    this.update({ s: clamp(s, 0, this.state.length) }, "seek");
  }

  /** A new path (after an edit): keep the position where it still exists. */
  setLength(length: number): void {
    const s = clamp(this.state.s, 0, length);
    this.update({ length, s, playing: this.state.playing && s < length }, "state");
    if (!this.state.playing) this.stop();
  }

  setSpeed(speed: number): void {
    if (speed > 0 && Number.isFinite(speed)) this.update({ speed }, "state");
  }

  play(): void {
    if (this.state.length <= 0) return;
    // Playing from the end starts over, as a media player does.
    const s = this.state.s >= this.state.length ? 0 : this.state.s;
    this.update({ playing: true, s }, "state");
    this.last = null;
    if (this.handle === null) this.handle = this.schedule(this.tick);
  }

  pause(): void {
    this.stop();
    this.update({ playing: false }, "state");
  }

  dispose(): void {
    this.stop();
    this.listeners.clear();
  }

  private tick = (now: number): void => {
    this.handle = null;
    if (!this.state.playing) return;
    const dt = this.last === null ? 0 : Math.min((now - this.last) / 1000, 0.25); // a hidden tab must not jump
    this.last = now;
    const s = Math.min(this.state.s + dt * this.state.speed, this.state.length);
    const done = s >= this.state.length;
    this.update({ s, playing: !done }, done ? "state" : "tick");
    if (!done) this.handle = this.schedule(this.tick);
  };

  private stop(): void {
    if (this.handle !== null) this.cancel(this.handle);
    this.handle = null;
    this.last = null;
  }

  private update(patch: Partial<PlaybackState>, reason: "seek" | "tick" | "state"): void {
    this.state = { ...this.state, ...patch };
    for (const listener of this.listeners) listener(this.state, reason);
  }
}

function clamp(v: number, lo: number, hi: number): number {
  return Math.max(lo, Math.min(hi, Number.isFinite(v) ? v : lo));
}
