// Every change goes through a command, so undo/redo come for free.
import type { Api, HazardIn } from "../api/client";
import { markEdit } from "./perf";
import type { Store } from "./store";

export interface Command {
  label: string;
  run(): Promise<void>;
  undo(): Promise<void>;
}

export class History {
  private done: Command[] = [];
  private undone: Command[] = [];
  private queue: Promise<void> = Promise.resolve();
  constructor(private onChange: () => void, private onError: (error: unknown) => void = () => {}) {}

  // Commands run one after another: each is based on the revision the previous one left.
  private enqueue(step: () => Promise<void>): Promise<void> {
    const next = this.queue.then(step);
    this.queue = next.catch((error) => this.onError(error));
    return next;
  }

  run(command: Command): Promise<void> {
    markEdit();
    return this.enqueue(async () => {
      await command.run();
      this.done.push(command);
      this.undone = [];
      this.onChange();
    });
  }

  undo(): Promise<void> {
    markEdit();
    return this.enqueue(async () => {
      const command = this.done.pop();
      if (!command) return;
      await command.undo();
      this.undone.push(command);
      this.onChange();
    });
  }

  redo(): Promise<void> {
    markEdit();
    return this.enqueue(async () => {
      const command = this.undone.pop();
      if (!command) return;
      await command.run();
      this.done.push(command);
      this.onChange();
    });
  }

  get canUndo(): boolean {
    return this.done.length > 0;
  }

  get canRedo(): boolean {
    return this.undone.length > 0;
  }
}

/** Fetch what a change affects: the plan's hazards and its simulation at the new revision. */
export async function refresh(api: Api, store: Store): Promise<void> {
  const view = store.get().view;
  if (!view) return;
  const [hazards, simulation] = await Promise.all([api.hazards(view.plan.id), api.simulation(view.plan.id)]);
  // A slow answer about an older revision must not roll the view back.
  const now = store.get().view;
  if (now && simulation.revision >= now.revision) store.view({ hazards, simulation, revision: simulation.revision });
}

/** After a refused edit (e.g. made on a stale revision): load the whole plan as it is now. */
export async function reload(api: Api, store: Store): Promise<void> {
  const view = store.get().view;
  if (!view) return;
  const [plan, waypoints] = await Promise.all([api.plan(view.plan.id), api.waypoints(view.plan.id)]);
  const now = store.get().view;
  if (now && waypoints.revision >= now.revision) store.view({ plan, waypoints: waypoints.waypoints });
  await refresh(api, store);
}

type Point = { x: number; y: number };

/**
 * Change the waypoint list; ``change`` sees the list as it is when the command runs. A drag passes
 * ``shownBefore``, the list before the drag began, so that undo goes back past the whole drag.
 */
export function editWaypoints(api: Api, store: Store, change: (current: Point[]) => Point[],
  shownBefore?: Point[]): Command {
  let before: Point[] = [];
  let after: Point[] | null = null;
  const apply = async (list: Point[]) => {
    const view = store.get().view!;
    const r = await api.setWaypoints(view.plan.id, list, view.revision);
    store.view({ waypoints: list, revision: r.revision });
    await refresh(api, store);
  };
  return {
    label: "waypoints",
    run: async () => {
      before = shownBefore ?? store.get().view!.waypoints;
      after = after ?? change(before);
      await apply(after);
    },
    undo: () => apply(before),
  };
}

export function addHazard(api: Api, store: Store, hazard: HazardIn): Command {
  let id: number | null = null;
  return {
    label: "add hazard",
    run: async () => {
      const view = store.get().view!;
      const r = await api.addHazard(view.plan.id, { ...hazard, revision: view.revision });
      id = r.hazard.id;
      store.view({ revision: r.revision });
      await refresh(api, store);
    },
    undo: async () => {
      const view = store.get().view!;
      const r = await api.deleteHazard(view.plan.id, id!, view.revision);
      store.view({ revision: r.revision });
      await refresh(api, store);
    },
  };
}

export function editHazard(api: Api, store: Store, id: number, next: HazardIn, before: HazardIn): Command {
  const apply = async (h: HazardIn) => {
    const view = store.get().view!;
    const r = await api.updateHazard(view.plan.id, id, h, view.revision);
    store.view({ revision: r.revision });
    await refresh(api, store);
  };
  return { label: "edit hazard", run: () => apply(next), undo: () => apply(before) };
}

export function deleteHazard(api: Api, store: Store, id: number, before: HazardIn): Command {
  let current = id;
  return {
    label: "delete hazard",
    run: async () => {
      const view = store.get().view!;
      const r = await api.deleteHazard(view.plan.id, current, view.revision);
      store.view({ revision: r.revision });
      await refresh(api, store);
    },
    undo: async () => {
      const view = store.get().view!;
      const r = await api.addHazard(view.plan.id, { ...before, revision: view.revision });
      current = r.hazard.id;
      store.view({ revision: r.revision });
      await refresh(api, store);
    },
  };
}

type Settings = { step: number; safe_distance: number; collision_distance: number; mode: "small_angle" | "exact" };

/** Change the plan's settings and rover preset (undo restores the previous ones). */
export function editSettings(api: Api, store: Store, next: { settings: Settings; rover: string }): Command {
  const plan = store.get().view!.plan;
  const before = { settings: plan.settings as Settings, rover: typeof plan.rover === "string" ? plan.rover : plan.rover.key };
  const apply = async (value: { settings: Settings; rover: string }) => {
    const view = store.get().view!;
    const updated = await api.updatePlan(view.plan.id, value, view.revision);
    store.view({ plan: updated, revision: updated.revision });
    await refresh(api, store);
  };
  return { label: "settings", run: () => apply(next), undo: () => apply(before) };
}

/** Add every hazard of a file; undo deletes the hazards it added (the server gives them new ids). */
export function importHazards(api: Api, store: Store, file: File, onDone: (count: number) => void): Command {
  let added: number[] = [];
  return {
    label: "import hazards",
    run: async () => {
      const view = store.get().view!;
      const before = new Set(view.hazards.map((h) => h.id));
      const r = await api.importPoints(view.plan.id, "hazards", file, view.revision);
      store.view({ revision: r.revision });
      await refresh(api, store);
      added = store.get().view!.hazards.filter((h) => !before.has(h.id)).map((h) => h.id);
      onDone(r.count);
    },
    undo: async () => {
      for (const id of added) {
        const view = store.get().view!;
        const r = await api.deleteHazard(view.plan.id, id, view.revision);
        store.view({ revision: r.revision });
      }
      await refresh(api, store);
    },
  };
}

/** Replace the waypoints by a file's; undo puts the previous list back. */
export function importWaypoints(api: Api, store: Store, file: File, onDone: (count: number) => void): Command {
  let before: Point[] = [];
  return {
    label: "import waypoints",
    run: async () => {
      const view = store.get().view!;
      before = view.waypoints;
      const r = await api.importPoints(view.plan.id, "waypoints", file, view.revision);
      const w = await api.waypoints(view.plan.id);
      store.view({ revision: r.revision, waypoints: w.waypoints });
      await refresh(api, store);
      onDone(r.count);
    },
    undo: async () => {
      const view = store.get().view!;
      const r = await api.setWaypoints(view.plan.id, before, view.revision);
      store.view({ waypoints: before, revision: r.revision });
      await refresh(api, store);
    },
  };
}
