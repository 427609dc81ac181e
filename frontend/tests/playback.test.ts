import { describe, expect, it } from "vitest";
import { Playback, type PlaybackState } from "../src/state/playback";

/**
 * A stand-in for requestAnimationFrame that the test steps by hand: `frame(now)` runs every
 * callback scheduled so far with the timestamp `now` (milliseconds, as rAF gives them).
 * Callbacks scheduled while a frame runs wait for the next frame, as with the real thing.
 */
class FakeFrames {
  private nextHandle = 1;
  readonly pending = new Map<number, (now: number) => void>();
  readonly cancelled: number[] = [];
  scheduled = 0;

  schedule = (callback: (now: number) => void): number => {
    const handle = this.nextHandle++;
    this.pending.set(handle, callback);
    this.scheduled++;
    return handle;
  };

  cancel = (handle: number): void => {
    this.cancelled.push(handle);
    this.pending.delete(handle);
  };

  frame(now: number): void {
    const callbacks = [...this.pending.values()];
    this.pending.clear();
    for (const callback of callbacks) callback(now);
  }
}

type Reason = "seek" | "tick" | "state";

/** A clock on fake frames, with every notification recorded (state copied: it is replaced, not mutated). */
function setup(length = 10) {
  const frames = new FakeFrames();
  const playback = new Playback(frames.schedule, frames.cancel);
  playback.setLength(length);
  const events: { reason: Reason; state: PlaybackState }[] = [];
  playback.subscribe((state, reason) => events.push({ reason, state: { ...state } }));
  return { frames, playback, events };
}

describe("Playback.seek", () => {
  it("moves to a distance inside the path and notifies with reason 'seek'", () => {
    const { playback, events } = setup(10);
    playback.seek(4.5);
    expect(playback.get().s).toBe(4.5);
    expect(events).toEqual([{ reason: "seek", state: { s: 4.5, length: 10, playing: false, speed: 2 } }]);
  });

  it("clamps to [0, length]", () => {
    const { playback } = setup(10);
    playback.seek(-3);
    expect(playback.get().s).toBe(0);
    playback.seek(12);
    expect(playback.get().s).toBe(10);
    playback.seek(10); // the end itself is a valid position
    expect(playback.get().s).toBe(10);
  });

  it("treats a non-finite distance as the start (a NaN from a bad slider value must not stick)", () => {
    const { playback } = setup(10);
    playback.seek(5);
    playback.seek(NaN);
    expect(playback.get().s).toBe(0);
  });

  it("stays at 0 while there is no path", () => {
    const { playback } = setup(0);
    playback.seek(3);
    expect(playback.get().s).toBe(0);
  });
});

describe("Playback.setLength", () => {
  it("keeps the position when the new path is still long enough", () => {
    const { playback, events } = setup(10);
    playback.seek(4);
    playback.setLength(20);
    expect(playback.get()).toMatchObject({ s: 4, length: 20 });
    expect(events.at(-1)!.reason).toBe("state");
  });

  it("clamps the position to the end of a shorter path", () => {
    const { playback } = setup(10);
    playback.seek(8);
    playback.setLength(3);
    expect(playback.get()).toMatchObject({ s: 3, length: 3 });
    playback.setLength(0); // the path was deleted
    expect(playback.get()).toMatchObject({ s: 0, length: 0 });
  });

  it("keeps playing when the position still lies inside the path", () => {
    const { frames, playback } = setup(10);
    playback.seek(2);
    playback.play();
    playback.setLength(20);
    expect(playback.get().playing).toBe(true);
    expect(frames.pending.size).toBe(1); // the running frame loop goes on
  });

  it("stops playing (and scheduling) when the new path ends at or before the position", () => {
    const { frames, playback } = setup(10);
    playback.seek(8);
    playback.play();
    playback.setLength(5);
    expect(playback.get()).toMatchObject({ s: 5, length: 5, playing: false });
    expect(frames.pending.size).toBe(0);
  });
});

describe("Playback.play", () => {
  it("advances s by speed × elapsed seconds on each frame, notifying with reason 'tick'", () => {
    const { frames, playback, events } = setup(10);
    playback.setSpeed(2);
    playback.play();
    expect(playback.get().playing).toBe(true);
    // The first frame only takes the time: there is no previous frame to measure from.
    frames.frame(1000);
    expect(playback.get().s).toBe(0);
    frames.frame(1100); // 0.1 s at 2 m/s
    expect(playback.get().s).toBeCloseTo(0.2, 12);
    frames.frame(1350); // 0.25 s more (exactly the cap: not shortened)
    expect(playback.get().s).toBeCloseTo(0.7, 12);
    playback.setSpeed(10); // a new speed applies from the next frame on
    frames.frame(1400); // 0.05 s at 10 m/s
    expect(playback.get().s).toBeCloseTo(1.2, 12);
    expect(events.filter((e) => e.reason === "tick")).toHaveLength(4);
  });

  it("starts from the current position", () => {
    const { frames, playback } = setup(10);
    playback.seek(6);
    playback.play();
    frames.frame(0);
    frames.frame(200);
    expect(playback.get().s).toBeCloseTo(6.4, 12);
  });

  it("caps a long gap between frames (a hidden tab) at 0.25 s", () => {
    const { frames, playback } = setup(100);
    playback.play();
    frames.frame(1000);
    frames.frame(61_000); // a minute in the background
    expect(playback.get().s).toBeCloseTo(0.25 * 2, 12); // not 120 m
    expect(playback.get().playing).toBe(true);
  });

  it("stops at the end exactly, notifies with reason 'state' and schedules no more frames", () => {
    const { frames, playback, events } = setup(1);
    playback.play();
    frames.frame(0);
    for (let t = 100; t <= 400; t += 100) frames.frame(t); // s = 0.8 after four 0.1 s frames
    expect(playback.get()).toMatchObject({ s: expect.closeTo(0.8, 12), playing: true });
    events.length = 0;
    frames.frame(600); // would overshoot to 1.2: clamped to the end
    expect(playback.get()).toMatchObject({ s: 1, playing: false });
    expect(events).toEqual([{ reason: "state", state: { s: 1, length: 1, playing: false, speed: 2 } }]);
    expect(frames.pending.size).toBe(0);
    frames.frame(700);
    expect(events).toHaveLength(1); // nothing more happens
  });

  it("restarts from 0 when played at the end, as a media player does", () => {
    const { frames, playback } = setup(10);
    playback.seek(10);
    playback.play();
    expect(playback.get()).toMatchObject({ s: 0, playing: true });
    frames.frame(0);
    frames.frame(100);
    expect(playback.get().s).toBeCloseTo(0.2, 12);
  });

  it("does nothing without a path (length 0): no notification, no frame", () => {
    const { frames, playback, events } = setup(0);
    playback.play();
    expect(playback.get().playing).toBe(false);
    expect(events).toEqual([]);
    expect(frames.scheduled).toBe(0);
  });

  it("schedules a single frame loop even when play is pressed twice", () => {
    const { frames, playback } = setup(10);
    playback.play();
    playback.play();
    expect(frames.pending.size).toBe(1);
    frames.frame(0);
    frames.frame(100);
    expect(playback.get().s).toBeCloseTo(0.2, 12); // advanced once per frame, not twice
  });

  it("notifies the start of playing with reason 'state'", () => {
    const { playback, events } = setup(10);
    playback.play();
    expect(events).toEqual([{ reason: "state", state: { s: 0, length: 10, playing: true, speed: 2 } }]);
  });
});

describe("Playback.pause", () => {
  it("stops playing, cancels the pending frame and notifies with reason 'state'", () => {
    const { frames, playback, events } = setup(10);
    playback.play();
    frames.frame(0);
    frames.frame(100);
    events.length = 0;
    playback.pause();
    expect(playback.get()).toMatchObject({ playing: false, s: expect.closeTo(0.2, 12) });
    expect(frames.cancelled).toHaveLength(1);
    expect(frames.pending.size).toBe(0);
    expect(events.map((e) => e.reason)).toEqual(["state"]);
  });

  it("does not count the paused time when playing again", () => {
    const { frames, playback } = setup(10);
    playback.play();
    frames.frame(0);
    frames.frame(100); // s = 0.2
    playback.pause();
    playback.play();
    frames.frame(100_100); // first frame after resuming: takes the time only
    expect(playback.get().s).toBeCloseTo(0.2, 12);
    frames.frame(100_200);
    expect(playback.get().s).toBeCloseTo(0.4, 12);
  });

  it("ignores a frame that was already on its way when paused (a stale callback)", () => {
    // A scheduler that cannot cancel (the callback fires anyway) must not move a paused clock.
    const stale: ((now: number) => void)[] = [];
    const leaky = new Playback((cb) => (stale.push(cb), 1), () => {});
    leaky.setLength(10);
    leaky.play();
    leaky.pause();
    stale.forEach((cb) => cb(1000));
    expect(leaky.get()).toMatchObject({ s: 0, playing: false });
    expect(stale).toHaveLength(1); // and it did not reschedule itself
  });
});

describe("Playback.setSpeed", () => {
  it("sets a positive speed and notifies with reason 'state'", () => {
    const { playback, events } = setup(10);
    playback.setSpeed(5);
    expect(playback.get().speed).toBe(5);
    expect(events.map((e) => e.reason)).toEqual(["state"]);
  });

  it("ignores zero, negative, NaN and infinite speeds, without notifying", () => {
    const { playback, events } = setup(10);
    for (const bad of [0, -1, NaN, Infinity, -Infinity]) playback.setSpeed(bad);
    expect(playback.get().speed).toBe(2); // the default
    expect(events).toEqual([]);
  });
});

describe("Playback listeners", () => {
  it("get the reasons 'seek', 'tick' and 'state' for seeking, frames and state changes", () => {
    const { frames, playback, events } = setup(10);
    playback.seek(1); // seek
    playback.setSpeed(1); // state
    playback.play(); // state
    frames.frame(0); // tick (dt = 0)
    frames.frame(100); // tick
    playback.pause(); // state
    expect(events.map((e) => e.reason)).toEqual(["seek", "state", "state", "tick", "tick", "state"]);
  });

  it("stop hearing after unsubscribing, and all are dropped by dispose", () => {
    const frames = new FakeFrames();
    const playback = new Playback(frames.schedule, frames.cancel);
    const a: Reason[] = [], b: Reason[] = [];
    const offA = playback.subscribe((_, reason) => a.push(reason));
    playback.subscribe((_, reason) => b.push(reason));
    playback.setLength(10);
    offA();
    playback.seek(3);
    expect(a).toEqual(["state"]);
    expect(b).toEqual(["state", "seek"]);
    playback.play();
    playback.dispose();
    expect(frames.pending.size).toBe(0); // dispose also stops the frame loop
    playback.seek(4);
    expect(b).toEqual(["state", "seek", "state"]);
  });
});
