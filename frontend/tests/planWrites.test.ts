import { describe, expect, it, vi } from "vitest";
import type { Api, Hazard, Plan, PlanState, Simulation } from "../src/api/client";
import type { PlanEvent } from "../src/api/live";
import { addHazard, editSettings, editWaypoints, importWaypoints } from "../src/state/commands";
import { applyEvent, changedBy, HAZARDS, NOT_HAZARDS, reload, write } from "../src/state/planWrites";
import { type PlanView, Store } from "../src/state/store";

const PLAN_ID = 3;
const simulation = (revision: number) => ({ revision, samples: null, segments: [], violations: [], hazards: [],
  summary: null }) as unknown as Simulation;
const hazard = (id: number) => ({ id, x: 1, y: 2, z: null, radius: 1, comment: "", source: "manual" }) as unknown as Hazard;
const plan = (revision: number) => ({ id: PLAN_ID, revision, rover: "m2020",
  settings: { step: 0.1, safe_distance: 1, collision_distance: 0.5, mode: "small_angle" } }) as unknown as Plan;

function storeAt(revision: number): Store {
  const store = new Store();
  const view: Partial<PlanView> = { plan: plan(revision), hazards: [], waypoints: [], simulation: null, revision };
  store.set({ route: { name: "plan", id: PLAN_ID }, view: view as PlanView });
  return store;
}

/** A server that answers every write with the next revision, and records what was asked. */
function fakeApi(start: number) {
  let revision = start;
  const next = () => ++revision;
  const spy = {
    setWaypoints: vi.fn(async (_plan: number, _list: unknown, _based: number) => ({ revision: next() })),
    addHazard: vi.fn(async (_plan: number, _h: unknown, _based: number) => ({ hazard: hazard(9), revision: next() })),
    updatePlan: vi.fn(async (_plan: number, _patch: unknown, _based: number) => plan(next())),
    hazards: vi.fn(async () => [hazard(9)]),
    simulation: vi.fn(async () => simulation(revision)),
    plan: vi.fn(async () => plan(revision)),
  };
  return { api: spy as unknown as Api, spy };
}

describe("write", () => {
  it("sends the open plan's revision and takes the one answered", async () => {
    const store = storeAt(5);
    const { api } = fakeApi(5);
    const send = vi.fn((planId: number, based: number) => api.setWaypoints(planId, [], based));
    await write({ api, store }, NOT_HAZARDS, send);
    expect(send).toHaveBeenCalledWith(PLAN_ID, 5);
    expect(store.get().view!.revision).toBe(6);
    expect(store.get().view!.simulation).toEqual(simulation(6));
  });

  it("fetches the hazards again only when the change is about hazards", async () => {
    const store = storeAt(1);
    const { api, spy } = fakeApi(1);
    await write({ api, store }, NOT_HAZARDS, async () => ({ revision: 2 }));
    expect(spy.hazards).not.toHaveBeenCalled();
    expect(spy.simulation).toHaveBeenCalledTimes(1);
    await write({ api, store }, HAZARDS, async () => ({ revision: 3 }));
    expect(spy.hazards).toHaveBeenCalledTimes(1);
  });

  it("fails without an open plan, sending nothing", async () => {
    const send = vi.fn(async () => ({ revision: 1 }));
    await expect(write({ api: fakeApi(0).api, store: new Store() }, HAZARDS, send)).rejects.toThrow();
    expect(send).not.toHaveBeenCalled();
  });
});

describe("commands refresh what they change", () => {
  it("a waypoint edit shows the new list, bases itself on the revision, and leaves the hazards alone", async () => {
    const store = storeAt(4);
    const { api, spy } = fakeApi(4);
    await editWaypoints({ api, store }, () => [{ x: 1, y: 1 }, { x: 2, y: 2 }]).run();
    expect(spy.setWaypoints).toHaveBeenCalledWith(PLAN_ID, [{ x: 1, y: 1 }, { x: 2, y: 2 }], 4);
    expect(spy.hazards).not.toHaveBeenCalled();
    const view = store.get().view!;
    expect(view.waypoints).toEqual([{ x: 1, y: 1 }, { x: 2, y: 2 }]);
    expect([view.revision, view.simulation?.revision]).toEqual([5, 5]);
  });

  it("a new hazard fetches the hazard list", async () => {
    const store = storeAt(4);
    const { api, spy } = fakeApi(4);
    await addHazard({ api, store }, { x: 1, y: 2, z: null, radius: 1, comment: "", source: "manual" }).run();
    expect(spy.addHazard.mock.calls[0][2]).toBe(4);
    expect(spy.hazards).toHaveBeenCalledTimes(1);
    expect(store.get().view!.hazards).toEqual([hazard(9)]);
  });

  it("a settings change shows the plan answered and fetches no hazards", async () => {
    const store = storeAt(4);
    const { api, spy } = fakeApi(4);
    const settings = { step: 0.2, safe_distance: 2, collision_distance: 1, mode: "exact" as const };
    await editSettings({ api, store }, { settings, rover: "m2020" }).run();
    expect(spy.updatePlan).toHaveBeenCalledWith(PLAN_ID, { settings, rover: "m2020" }, 4);
    expect(spy.hazards).not.toHaveBeenCalled();
    expect(store.get().view!.plan.revision).toBe(5);
  });
});

describe("a waypoints import", () => {
  it("shows the waypoints the server read from the file, from its answer alone", async () => {
    const store = storeAt(4);
    const { spy } = fakeApi(4);
    const read = [{ x: 1, y: 2 }, { x: 3, y: 4 }];
    const importPoints = vi.fn(async (_plan: number, _what: string, _file: File, _based: number) =>
      ({ revision: 5, plan_id: PLAN_ID, count: 2, hazards: [], waypoints: read }));
    const waypoints = vi.fn();
    const counted: number[] = [];
    await importWaypoints({ api: { ...spy, importPoints, waypoints } as unknown as Api, store },
      new File(["x,y"], "w.csv"), (n) => counted.push(n)).run();
    expect(importPoints.mock.calls[0][3]).toBe(4);
    expect(waypoints).not.toHaveBeenCalled();
    expect(store.get().view!.waypoints).toEqual(read);
    expect([store.get().view!.revision, counted]).toEqual([5, [2]]);
  });
});

describe("other people's changes", () => {
  const event = (kind: string, revision: number, payload: Record<string, unknown> = {}) =>
    ({ event_id: 1, plan_id: PLAN_ID, revision, kind, payload, author: "b" }) as PlanEvent;

  it("fetch the hazards only for events about hazards (or of an unknown kind)", () => {
    expect(changedBy("waypoints_set")).toEqual(NOT_HAZARDS);
    expect(changedBy("plan_updated")).toEqual(NOT_HAZARDS);
    for (const kind of ["hazard_added", "hazard_updated", "hazard_deleted", "hazards_imported", "something_new"]) {
      expect(changedBy(kind)).toEqual(HAZARDS);
    }
  });

  it("an event at a revision the view already has fetches nothing", async () => {
    const store = storeAt(6);
    const { api, spy } = fakeApi(6);
    await applyEvent({ api, store }, event("hazard_added", 6));
    expect(spy.simulation).not.toHaveBeenCalled();
  });

  it("new waypoints come from the event itself; the simulation is fetched", async () => {
    const store = storeAt(6);
    const { api, spy } = fakeApi(7);
    await applyEvent({ api, store }, event("waypoints_set", 7, { waypoints: [{ x: 5, y: 5 }] }));
    expect(store.get().view!.waypoints).toEqual([{ x: 5, y: 5 }]);
    expect(spy.hazards).not.toHaveBeenCalled();
    expect(store.get().view!.revision).toBe(7);
  });

  it("a settings change fetches the plan", async () => {
    const store = storeAt(6);
    const { api, spy } = fakeApi(7);
    await applyEvent({ api, store }, event("plan_updated", 7));
    expect(spy.plan).toHaveBeenCalledWith(PLAN_ID);
    expect(store.get().view!.plan.revision).toBe(7);
  });
});

describe("reload", () => {
  const state = (revision: number) => ({ revision, plan: plan(revision), hazards: [hazard(4), hazard(5)],
    waypoints: [{ x: 1, y: 2 }, { x: 3, y: 4 }], simulation: simulation(revision) }) as unknown as PlanState;

  it("shows the whole plan as the server has it, from one request", async () => {
    const store = storeAt(2);
    const planState = vi.fn(async () => state(7));
    await reload({ planState } as unknown as Api, store);
    expect(planState).toHaveBeenCalledWith(PLAN_ID);
    const view = store.get().view!;
    expect([view.revision, view.plan.revision, view.simulation?.revision]).toEqual([7, 7, 7]);
    expect(view.hazards.map((h) => h.id)).toEqual([4, 5]);
    expect(view.waypoints).toEqual([{ x: 1, y: 2 }, { x: 3, y: 4 }]);
  });

  it("keeps a newer view than the answer it gets", async () => {
    const store = storeAt(9);
    await reload({ planState: async () => state(7) } as unknown as Api, store);
    expect(store.get().view!.revision).toBe(9);
    expect(store.get().view!.hazards).toEqual([]);
  });
});
