import { describe, expect, it, vi } from "vitest";
import type { Api, Plan, Simulation } from "../src/api/client";
import { type Command, History } from "../src/state/history";
import { refreshSimulation } from "../src/state/planWrites";
import { type PlanView, Store } from "../src/state/store";

/** A promise settled from outside, to make a step slow on purpose. */
function deferred<T = void>() {
  let resolve!: (value: T) => void;
  let reject!: (error: unknown) => void;
  const promise = new Promise<T>((res, rej) => {
    resolve = res;
    reject = rej;
  });
  return { promise, resolve, reject };
}

/** Let every pending microtask (and the ones they queue) run. */
const settle = () => new Promise<void>((resolve) => setTimeout(resolve, 0));

/** A command that records its runs and undos in `log`; `run`/`undo` may wait on a gate. */
function command(name: string, log: string[], gate?: { run?: Promise<void>; undo?: Promise<void> }): Command {
  return {
    label: name,
    run: async () => {
      log.push(`${name}.run`);
      await gate?.run;
      log.push(`${name}.run done`);
    },
    undo: async () => {
      log.push(`${name}.undo`);
      await gate?.undo;
      log.push(`${name}.undo done`);
    },
  };
}

describe("History", () => {
  it("runs commands one after another, in order, even when the first is slow", async () => {
    const log: string[] = [];
    const history = new History(() => log.push("change"));
    const slow = deferred();
    const a = history.run(command("a", log, { run: slow.promise }));
    const b = history.run(command("b", log));
    const c = history.run(command("c", log));
    await settle();
    expect(log).toEqual(["a.run"]); // b and c wait for a
    slow.resolve();
    await Promise.all([a, b, c]);
    expect(log).toEqual(["a.run", "a.run done", "change", "b.run", "b.run done", "change",
      "c.run", "c.run done", "change"]);
  });

  it("queues undo and redo behind a slow command too", async () => {
    const log: string[] = [];
    const history = new History(() => {});
    const slow = deferred();
    const run = history.run(command("a", log, { run: slow.promise }));
    const undo = history.undo();
    await settle();
    expect(log).toEqual(["a.run"]);
    expect(history.canUndo).toBe(false); // a is not done yet
    slow.resolve();
    await Promise.all([run, undo]);
    expect(log).toEqual(["a.run", "a.run done", "a.undo", "a.undo done"]);
    expect(history.canUndo).toBe(false);
    expect(history.canRedo).toBe(true);
  });

  it("undoes the latest first and redoes in the original order", async () => {
    const log: string[] = [];
    const history = new History(() => {});
    await history.run(command("a", log));
    await history.run(command("b", log));
    log.length = 0;
    await history.undo();
    await history.undo();
    expect(log).toEqual(["b.undo", "b.undo done", "a.undo", "a.undo done"]);
    log.length = 0;
    await history.redo();
    await history.redo();
    expect(log).toEqual(["a.run", "a.run done", "b.run", "b.run done"]);
  });

  it("tracks canUndo and canRedo", async () => {
    const log: string[] = [];
    const history = new History(() => {});
    expect([history.canUndo, history.canRedo]).toEqual([false, false]);
    await history.run(command("a", log));
    expect([history.canUndo, history.canRedo]).toEqual([true, false]);
    await history.run(command("b", log));
    await history.undo();
    expect([history.canUndo, history.canRedo]).toEqual([true, true]);
    await history.undo();
    expect([history.canUndo, history.canRedo]).toEqual([false, true]);
    await history.redo();
    expect([history.canUndo, history.canRedo]).toEqual([true, true]);
    await history.redo();
    expect([history.canUndo, history.canRedo]).toEqual([true, false]);
  });

  it("treats undo and redo with nothing to do as no-ops", async () => {
    const onChange = vi.fn();
    const history = new History(onChange);
    await history.undo();
    await history.redo();
    expect(onChange).not.toHaveBeenCalled();
    expect([history.canUndo, history.canRedo]).toEqual([false, false]);
  });

  it("calls onChange once per completed step", async () => {
    const onChange = vi.fn();
    const history = new History(onChange);
    await history.run(command("a", []));
    await history.undo();
    await history.redo();
    expect(onChange).toHaveBeenCalledTimes(3);
  });

  it("reports a failing command to onError and keeps it out of the history", async () => {
    const onChange = vi.fn();
    const onError = vi.fn();
    const history = new History(onChange, onError);
    const log: string[] = [];
    await history.run(command("a", log));
    onChange.mockClear();
    const failure = new Error("409 stale revision");
    const bad: Command = { label: "bad", run: () => Promise.reject(failure), undo: vi.fn(() => Promise.resolve()) };
    // The caller's promise rejects as well (History's own catch handles it, so `void history.run(...)` is safe).
    await expect(history.run(bad)).rejects.toBe(failure);
    expect(onError).toHaveBeenCalledTimes(1);
    expect(onError).toHaveBeenCalledWith(failure);
    expect(onChange).not.toHaveBeenCalled();
    // Undo skips the failed command and undoes the one before it.
    log.length = 0;
    await history.undo();
    expect(bad.undo).not.toHaveBeenCalled();
    expect(log).toEqual(["a.undo", "a.undo done"]);
    expect(history.canUndo).toBe(false);
  });

  it("keeps running queued commands after one fails", async () => {
    const onError = vi.fn();
    const history = new History(() => {}, onError);
    const log: string[] = [];
    const gate = deferred();
    const bad: Command = {
      label: "bad",
      run: async () => {
        await gate.promise;
        throw new Error("boom");
      },
      undo: () => Promise.resolve(),
    };
    const first = history.run(bad);
    const second = history.run(command("b", log));
    gate.resolve();
    await expect(first).rejects.toThrow("boom");
    await second;
    expect(log).toEqual(["b.run", "b.run done"]);
    expect(onError).toHaveBeenCalledTimes(1);
    expect(history.canUndo).toBe(true);
  });

  it("keeps the redo stack when a command fails, and clears it on a new command", async () => {
    const history = new History(() => {}, () => {});
    const log: string[] = [];
    await history.run(command("a", log));
    await history.undo();
    expect(history.canRedo).toBe(true);
    await history.run({ label: "bad", run: () => Promise.reject(new Error("no")), undo: () => Promise.resolve() })
      .catch(() => {});
    expect(history.canRedo).toBe(true); // a failed command changed nothing
    await history.run(command("b", log));
    expect(history.canRedo).toBe(false);
    log.length = 0;
    await history.redo(); // nothing left to redo: a is gone
    expect(log).toEqual([]);
    expect(history.canUndo).toBe(true);
    await history.undo();
    expect(log).toEqual(["b.undo", "b.undo done"]);
  });
});

// --- refreshSimulation --------------------------------------------------------------------------

const PLAN_ID = 7;

function simulation(revision: number): Simulation {
  return { revision, samples: null, segments: [], violations: [], hazards: [], turns: [], summary: null };
}

/** A store with plan PLAN_ID open, showing the simulation of ``shown`` (only what refreshSimulation reads). */
function storeShowing(shown: number | null): Store {
  const store = new Store();
  const view: Partial<PlanView> = { plan: { id: PLAN_ID } as Plan, hazards: [], revision: shown ?? 1,
    simulation: shown === null ? null : simulation(shown) };
  store.set({ route: { name: "plan", id: PLAN_ID }, view: view as PlanView });
  return store;
}

/** The network: each simulation call answered when the test says so. */
function slowApi() {
  const calls: ReturnType<typeof deferred<Simulation>>[] = [];
  const api = { simulation: vi.fn((_planId: number) => { const d = deferred<Simulation>(); calls.push(d); return d.promise; }) };
  return { api: api as unknown as Api, spy: api, answer: (k: number, revision: number) => calls[k].resolve(simulation(revision)) };
}

describe("refreshSimulation", () => {
  it("does nothing without an open plan", async () => {
    const { api, spy } = slowApi();
    await refreshSimulation(api, new Store());
    expect(spy.simulation).not.toHaveBeenCalled();
  });

  it("shows the simulation answered and takes its revision as seen", async () => {
    const store = storeShowing(3);
    const { api, spy, answer } = slowApi();
    const done = refreshSimulation(api, store);
    expect(spy.simulation).toHaveBeenCalledWith(PLAN_ID);
    answer(0, 4);
    await done;
    expect([store.get().view!.simulation?.revision, store.get().view!.revision]).toEqual([4, 4]);
  });

  it("never rolls back when a slow answer arrives after a newer one", async () => {
    const store = storeShowing(3);
    const { api, answer } = slowApi();
    const slow = refreshSimulation(api, store);
    const fast = refreshSimulation(api, store);
    answer(1, 5);
    await fast;
    answer(0, 4);
    await slow;
    expect([store.get().view!.simulation?.revision, store.get().view!.revision]).toEqual([5, 5]);
  });

  it("drops the answer when the plan was closed meanwhile", async () => {
    const store = storeShowing(null);
    const { api, answer } = slowApi();
    const done = refreshSimulation(api, store);
    store.set({ view: null });
    answer(0, 2);
    await done;
    expect(store.get().view).toBeNull();
  });
});
