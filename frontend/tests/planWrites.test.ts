import { describe, expect, it, vi } from "vitest";
import { type Api, ApiError, type Hazard, type HazardIn, type Plan, type PlanState, type Simulation,
  type Waypoint } from "../src/api/client";
import type { PlanEvent } from "../src/api/live";
import { addHazard, deleteHazard, editHazard, editSettings, editWaypoints, importWaypoints } from "../src/state/commands";
import { type Choice, Conflicts, KeptTheirs } from "../src/state/conflicts";
import type { PlanContext } from "../src/state/context";
import { History } from "../src/state/history";
import { applyEvent, reload, write } from "../src/state/planWrites";
import { Playback } from "../src/state/playback";
import { PlanJobs } from "../src/state/jobs";
import { Presence } from "../src/state/presence";
import { type PlanView, Store } from "../src/state/store";
import { WrittenVersions } from "../src/state/written";

const PLAN_ID = 3;
const SETTINGS = { step: 0.1, safe_distance: 1, collision_distance: 0.5, mode: "small_angle" as const };
const simulation = (revision: number) => ({ revision, samples: null, segments: [], violations: [], hazards: [],
  turns: [], summary: null }) as unknown as Simulation;
const newHazard = (x: number, comment = ""): HazardIn => ({ x, y: 2, z: null, radius: 1, comment, source: "manual" });

/**
 * The server's version rule (docs/design.md §8.1) in memory: every write raises the revision; a write
 * based on a version is refused (409 edit_conflict, with the object now) only if that object changed
 * after it. ``colleague`` writes as someone else would, bypassing this client.
 */
class ModelServer {
  revision = 1;
  hazards = new Map<number, Hazard>();
  waypoints: Waypoint[] = [];
  waypointsVersion = 1;
  plan = { id: PLAN_ID, name: "p", rover: "m2020", terrain_id: 1, settings: SETTINGS, revision: 1, version: 1,
    settings_version: 1, waypoints_version: 1 } as unknown as Plan;
  private nextId = 1;
  calls: { method: string; version: number | null }[] = [];

  private check(method: string, version: number | null, what: string, current: number, now: unknown) {
    this.calls.push({ method, version });
    if (version !== null && current > version) {
      throw new ApiError(409, "edit_conflict", `the ${what} changed`, "If-Match", [], { code: "edit_conflict",
        message: "", object: what, current: now as Record<string, never>, current_version: current,
        current_revision: this.revision, changed_by: "bea", changed_at: "2026-12-21T10:00:00Z" });
    }
    return ++this.revision;
  }

  private stored(id: number, h: HazardIn, version: number): Hazard {
    const hazard = { ...h, id, version, author: "me", created_at: "", updated_at: "" } as Hazard;
    this.hazards.set(id, hazard);
    return hazard;
  }

  api: Partial<Api> = {
    addHazard: async (_p, h) => ({ hazard: this.stored(this.nextId++, h, this.check("add", null, "hazard", 0, null)),
      revision: this.revision }),
    updateHazard: async (_p, id, h, version) => {
      const old = this.hazards.get(id)!;
      return { hazard: this.stored(id, h, this.check("update", version, "hazard", old.version, old)), revision: this.revision };
    },
    deleteHazard: async (_p, id, version) => {
      const old = this.hazards.get(id)!;
      this.check("delete", version, "hazard", old.version, old);
      this.hazards.delete(id);
      return { deleted: id, revision: this.revision };
    },
    setWaypoints: async (_p, list, version) => {
      this.waypointsVersion = this.check("waypoints", version, "waypoints", this.waypointsVersion,
        { waypoints: this.waypoints, version: this.waypointsVersion });
      this.waypoints = list;
      return { revision: this.revision, plan_id: PLAN_ID, waypoints: list };
    },
    updatePlan: async (_p, patch, version) => {
      const revision = this.check("plan", version, "settings", this.plan.settings_version, this.plan);
      this.plan = { ...this.plan, ...patch, revision, settings_version: revision } as Plan;
      return this.plan;
    },
    importPoints: async (_p, _what, _file, version) => {
      const read = [{ x: 1, y: 2 }, { x: 3, y: 4 }];
      this.waypointsVersion = this.check("import", version, "waypoints", this.waypointsVersion, null);
      this.waypoints = read;
      return { revision: this.revision, plan_id: PLAN_ID, count: 2, hazards: [], waypoints: read };
    },
    simulation: async () => simulation(this.revision),
    plan: async () => ({ ...this.plan, revision: this.revision }),
    hazards: async () => [...this.hazards.values()],
  };

  /** Someone else's change of hazard ``id``; returns the event it makes. */
  colleagueMoves(id: number, x: number): PlanEvent {
    const hazard = this.stored(id, { ...this.hazards.get(id)!, x } as HazardIn, ++this.revision);
    return event("hazard_updated", this.revision, { hazard });
  }

  colleagueSetsWaypoints(list: Waypoint[]): PlanEvent {
    this.waypoints = list;
    this.waypointsVersion = ++this.revision;
    return event("waypoints_set", this.revision, { waypoints: list });
  }
}

const event = (kind: string, revision: number, payload: Record<string, unknown> = {}) =>
  ({ event_id: revision, plan_id: PLAN_ID, revision, kind, payload, author: "bea" }) as PlanEvent;

/** An open plan as the server shows it, answering conflicts with ``choices`` in turn. */
function open(server: ModelServer, choices: Choice[] = []): PlanContext & { asked: string[] } {
  const store = new Store();
  const view: Partial<PlanView> = { plan: server.plan, hazards: [...server.hazards.values()], waypoints: server.waypoints,
    waypointsVersion: server.waypointsVersion, simulation: null, revision: server.revision };
  store.set({ route: { name: "plan", id: PLAN_ID }, view: view as PlanView });
  const conflicts = new Conflicts();
  const asked: string[] = [];
  conflicts.subscribe((c) => {
    if (!c) return;
    asked.push(`${c.label}: ${c.what} by ${c.changedBy}`);
    conflicts.answer(choices.shift() ?? "theirs");
  });
  return { api: server.api as Api, store, history: new History(), playback: new Playback(), conflicts,
    written: new WrittenVersions(), presence: new Presence(), jobs: new PlanJobs(server.api as Api), asked };
}

describe("a write", () => {
  it("names the version given, shows its answer and the simulation of the new revision", async () => {
    const server = new ModelServer();
    const ctx = open(server);
    const answer = await write(ctx, { label: "w", version: 1, mine: null,
      send: (plan, v) => ctx.api.setWaypoints(plan, [{ x: 1, y: 1 }], v!), shown: (a) => ({ waypoints: a.waypoints }) });
    expect(server.calls).toEqual([{ method: "waypoints", version: 1 }]);
    const view = ctx.store.get().view!;
    expect([answer.revision, view.revision, view.simulation?.revision, view.waypoints]).toEqual([2, 2, 2, [{ x: 1, y: 1 }]]);
  });

  it("fetches the new revision's simulation once, though its own event asks for it too", async () => {
    const server = new ModelServer();
    const ctx = open(server);
    const fetches = vi.spyOn(server.api, "simulation");
    const saving = write(ctx, { label: "w", version: 1, mine: null,
      send: (plan, v) => ctx.api.setWaypoints(plan, [{ x: 1, y: 1 }], v!), shown: (a) => ({ waypoints: a.waypoints }) });
    const answer = await saving;
    // The stream brings the same change back (this user's event), before or after the write's fetch ended.
    await applyEvent(ctx, event("waypoints_set", answer.revision, { waypoints: [{ x: 1, y: 1 }] }));
    expect(fetches).toHaveBeenCalledTimes(1);
    const racing = write(ctx, { label: "w", version: 2, mine: null,
      send: (plan, v) => ctx.api.setWaypoints(plan, [{ x: 2, y: 2 }], v!), shown: (a) => ({ waypoints: a.waypoints }) });
    await Promise.resolve(); await Promise.resolve(); await Promise.resolve(); // the write answered, its fetch runs
    await Promise.all([racing, applyEvent(ctx, event("waypoints_set", 3, { waypoints: [{ x: 2, y: 2 }] }))]);
    expect(fetches).toHaveBeenCalledTimes(2);
    expect(ctx.store.get().view!.simulation?.revision).toBe(3);
  });

  it("fails without an open plan, sending nothing", async () => {
    const server = new ModelServer();
    const ctx = open(server);
    ctx.store.set({ view: null });
    const send = vi.fn(async () => ({ revision: 1 }));
    await expect(write(ctx, { label: "w", version: null, mine: null, send, shown: () => ({}) })).rejects.toThrow();
    expect(send).not.toHaveBeenCalled();
  });
});

describe("edits of different objects never conflict", () => {
  it("a hazard edit based on the hazard's version succeeds after a colleague's waypoints and other hazard", async () => {
    const server = new ModelServer();
    const setup = open(server);
    await addHazard(setup, newHazard(1, "a")).run();
    await addHazard(setup, newHazard(5, "b")).run();
    const ctx = open(server);
    const [a, b] = ctx.store.get().view!.hazards;
    await applyEvent(ctx, server.colleagueSetsWaypoints([{ x: 9, y: 9 }, { x: 8, y: 8 }]));
    await applyEvent(ctx, server.colleagueMoves(b.id, 6));
    await ctx.history.run(editHazard(ctx, a.id, { ...newHazard(2, "a, moved") }, newHazard(1, "a"), a.version));
    const view = ctx.store.get().view!;
    expect(ctx.asked).toEqual([]);
    expect(view.hazards.map((h) => [h.x, h.comment])).toEqual([[2, "a, moved"], [6, "b"]]);
    expect(view.waypoints).toEqual([{ x: 9, y: 9 }, { x: 8, y: 8 }]);
  });

  it("a waypoint change queued behind a colleague's lands on their list", async () => {
    const server = new ModelServer();
    const ctx = open(server);
    await applyEvent(ctx, server.colleagueSetsWaypoints([{ x: 1, y: 1 }]));
    await ctx.history.run(editWaypoints(ctx, (list) => [...list, { x: 2, y: 2 }]));
    expect(server.waypoints).toEqual([{ x: 1, y: 1 }, { x: 2, y: 2 }]);
    expect(ctx.asked).toEqual([]);
  });

  it("a settings change sends the settings only, so a colleague's rename does not refuse it", async () => {
    const server = new ModelServer();
    const ctx = open(server);
    await editSettings(ctx, { settings: { ...SETTINGS, step: 0.2 }, rover: "m2020" }).run();
    expect(ctx.store.get().view!.plan.settings.step).toBe(0.2);
    expect(server.calls).toEqual([{ method: "plan", version: 1 }]);
  });
});

describe("this user's own writes", () => {
  it("two quick edits of one hazard, the second made before the first was saved, do not conflict", async () => {
    const server = new ModelServer();
    await addHazard(open(server), newHazard(1)).run();
    const ctx = open(server);
    const h = ctx.store.get().view!.hazards[0];
    const first = ctx.history.run(editHazard(ctx, h.id, newHazard(2), newHazard(1), h.version));
    const second = ctx.history.run(editHazard(ctx, h.id, newHazard(3), newHazard(2), h.version)); // seen: the old one
    await Promise.all([first, second]);
    expect(ctx.asked).toEqual([]);
    expect(server.hazards.get(h.id)!.x).toBe(3);
    await ctx.history.undo();
    await ctx.history.undo();
    expect([server.hazards.get(h.id)!.x, ctx.asked]).toEqual([1, []]);
  });
});

describe("a true conflict is the user's choice", () => {
  async function conflicted(choices: Choice[]) {
    const server = new ModelServer();
    await addHazard(open(server), newHazard(1, "rock")).run();
    const ctx = open(server, choices);
    const h = ctx.store.get().view!.hazards[0];
    await applyEvent(ctx, server.colleagueMoves(h.id, 7)); // theirs
    const mine = editHazard(ctx, h.id, newHazard(3, "mine"), newHazard(1, "rock"), h.version); // based on before theirs
    return { server, ctx, h, mine };
  }

  it("keep mine: the same edit, based on their version", async () => {
    const { server, ctx, h, mine } = await conflicted(["mine"]);
    await ctx.history.run(mine);
    expect(ctx.asked).toEqual(["edit hazard: hazard by bea"]);
    expect(server.hazards.get(h.id)!.comment).toBe("mine");
    expect(ctx.store.get().view!.hazards[0].x).toBe(3);
  });

  it("keep theirs: nothing is written, their hazard is shown, the command is not recorded", async () => {
    const { server, ctx, h, mine } = await conflicted(["theirs"]);
    await expect(ctx.history.run(mine)).rejects.toBeInstanceOf(KeptTheirs);
    expect(server.hazards.get(h.id)!.x).toBe(7);
    expect(ctx.store.get().view!.hazards[0].x).toBe(7);
    expect(ctx.history.canUndo).toBe(false);
  });

  it("undo after a colleague changed the same hazard asks instead of reverting their edit", async () => {
    const server = new ModelServer();
    await addHazard(open(server), newHazard(1, "rock")).run();
    const ctx = open(server, ["theirs"]);
    const h = ctx.store.get().view!.hazards[0];
    await ctx.history.run(editHazard(ctx, h.id, newHazard(2, "mine"), newHazard(1, "rock"), h.version));
    await applyEvent(ctx, server.colleagueMoves(h.id, 9));
    await expect(ctx.history.undo()).rejects.toBeInstanceOf(KeptTheirs);
    expect(ctx.asked).toEqual(["undo edit hazard: hazard by bea"]);
    expect(server.hazards.get(h.id)!.x).toBe(9);
  });

  it("undo of an added hazard and of a deletion are based on what the command itself wrote", async () => {
    const server = new ModelServer();
    const ctx = open(server);
    await ctx.history.run(addHazard(ctx, newHazard(1)));
    const added = ctx.store.get().view!.hazards[0];
    await ctx.history.run(deleteHazard(ctx, added.id, newHazard(1), added.version));
    await ctx.history.undo(); // adds it again, with a new id
    await ctx.history.undo(); // deletes that one
    expect(server.hazards.size).toBe(0);
    expect(server.calls.map((c) => c.method)).toEqual(["add", "delete", "add", "delete"]);
    expect(server.calls[3].version).toBe(4); // the version the re-add wrote
    expect(ctx.asked).toEqual([]);
  });

  it("a waypoints drag based on the list it started from conflicts with a colleague's change during it", async () => {
    const server = new ModelServer();
    const ctx = open(server, ["mine"]);
    const before = ctx.store.get().view!.waypoints;
    const version = ctx.store.get().view!.waypointsVersion;
    await applyEvent(ctx, server.colleagueSetsWaypoints([{ x: 5, y: 5 }]));
    await ctx.history.run(editWaypoints(ctx, () => [{ x: 1, y: 1 }, { x: 2, y: 2 }], before, version));
    expect(ctx.asked).toEqual(["waypoints: waypoints by bea"]);
    expect(server.waypoints).toEqual([{ x: 1, y: 1 }, { x: 2, y: 2 }]);
  });
});

describe("other people's changes", () => {
  it("an older event after a newer one changes nothing", async () => {
    const server = new ModelServer();
    await addHazard(open(server), newHazard(1)).run();
    const ctx = open(server);
    const id = ctx.store.get().view!.hazards[0].id;
    const older = server.colleagueMoves(id, 4);
    const newer = server.colleagueMoves(id, 5);
    await applyEvent(ctx, newer);
    await applyEvent(ctx, older);
    expect(ctx.store.get().view!.hazards[0].x).toBe(5);
    await applyEvent(ctx, event("waypoints_set", 2, { waypoints: [] })); // older than the list shown? no: newer
    const list = ctx.store.get().view!.waypoints;
    await applyEvent(ctx, server.colleagueSetsWaypoints([{ x: 3, y: 3 }]));
    await applyEvent(ctx, event("waypoints_set", 2, { waypoints: list }));
    expect(ctx.store.get().view!.waypoints).toEqual([{ x: 3, y: 3 }]);
  });

  it("a deletion removes the hazard; an import fetches the list; a plan change fetches the plan", async () => {
    const server = new ModelServer();
    await addHazard(open(server), newHazard(1)).run();
    const ctx = open(server);
    const id = ctx.store.get().view!.hazards[0].id;
    server.hazards.delete(id);
    await applyEvent(ctx, event("hazard_deleted", ++server.revision, { hazard_id: id }));
    expect(ctx.store.get().view!.hazards).toEqual([]);
    await addHazard(open(server), newHazard(2)).run();
    await applyEvent(ctx, event("hazards_imported", server.revision, { count: 1 }));
    expect(ctx.store.get().view!.hazards.map((h) => h.x)).toEqual([2]);
    await applyEvent(ctx, event("plan_updated", server.revision));
    expect(ctx.store.get().view!.plan.revision).toBe(server.revision);
  });
});

describe("a waypoints import", () => {
  it("shows the waypoints the server read from the file, from its answer alone, based on the list's version", async () => {
    const server = new ModelServer();
    const ctx = open(server);
    const counted: number[] = [];
    await importWaypoints(ctx, new File(["x,y"], "w.csv"), (n) => counted.push(n)).run();
    expect(server.calls).toEqual([{ method: "import", version: 1 }]);
    const view = ctx.store.get().view!;
    expect([view.waypoints, view.waypointsVersion, counted]).toEqual([[{ x: 1, y: 2 }, { x: 3, y: 4 }], 2, [2]]);
  });
});

describe("reload", () => {
  const state = (revision: number) => ({ revision, plan: { id: PLAN_ID, revision, waypoints_version: revision - 1 },
    hazards: [{ id: 4 }, { id: 5 }], waypoints: [{ x: 1, y: 2 }], simulation: simulation(revision) }) as unknown as PlanState;

  it("shows the whole plan as the server has it, from one request", async () => {
    const ctx = open(new ModelServer());
    const planState = vi.fn(async () => state(7));
    await reload({ planState } as unknown as Api, ctx.store);
    expect(planState).toHaveBeenCalledWith(PLAN_ID);
    const view = ctx.store.get().view!;
    expect([view.revision, view.plan.revision, view.simulation?.revision, view.waypointsVersion]).toEqual([7, 7, 7, 6]);
    expect(view.hazards.map((h) => h.id)).toEqual([4, 5]);
  });

  it("keeps a newer view than the answer it gets", async () => {
    const server = new ModelServer();
    server.revision = 9;
    const ctx = open(server);
    await reload({ planState: async () => state(7) } as unknown as Api, ctx.store);
    expect(ctx.store.get().view!.revision).toBe(9);
  });
});
