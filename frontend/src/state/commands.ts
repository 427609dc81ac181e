// Every change to a plan is a command (state/history.ts), so undo and redo come for free. Each
// goes through ``write`` (state/planWrites.ts): based on the current revision, and fetching again
// only what it changed.
import type { Hazard, HazardIn, PlanSettings, Waypoint } from "../api/client";
import type { AppContext } from "./context";
import type { Command } from "./history";
import { HAZARDS, LATER, NOT_HAZARDS, refresh, write } from "./planWrites";

type Point = Waypoint;

/** A stored hazard as the input that would recreate it (for undo, and for a drag's draft). */
export const hazardIn = (h: Hazard): HazardIn => ({ x: h.x, y: h.y, z: h.z, radius: h.radius, comment: h.comment,
  source: h.source === "auto" ? "auto" : "manual" });

/**
 * Change the waypoint list; ``change`` sees the list as it is when the command runs. A drag passes
 * ``shownBefore``, the list before the drag began, so that undo goes back past the whole drag.
 */
export function editWaypoints(ctx: AppContext, change: (current: Point[]) => Point[], shownBefore?: Point[]): Command {
  let before: Point[] = [];
  let after: Point[] | null = null;
  const apply = (list: Point[]) => setWaypoints(ctx, list);
  return {
    label: "waypoints",
    run: async () => {
      before = shownBefore ?? ctx.store.get().view!.waypoints;
      after = after ?? change(before);
      await apply(after);
    },
    undo: () => apply(before),
  };
}

async function setWaypoints(ctx: AppContext, list: Point[]): Promise<void> {
  await write(ctx, NOT_HAZARDS, (plan, revision) => ctx.api.setWaypoints(plan, list, revision), () => ({ waypoints: list }));
}

const addOne = (ctx: AppContext, h: HazardIn) =>
  write(ctx, HAZARDS, (plan, revision) => ctx.api.addHazard(plan, h, revision));
const deleteOne = (ctx: AppContext, id: number) =>
  write(ctx, HAZARDS, (plan, revision) => ctx.api.deleteHazard(plan, id, revision));

export function addHazard(ctx: AppContext, hazard: HazardIn): Command {
  let id: number | null = null;
  return {
    label: "add hazard",
    run: async () => { id = (await addOne(ctx, hazard)).hazard.id; },
    undo: async () => { await deleteOne(ctx, id!); },
  };
}

export function editHazard(ctx: AppContext, id: number, next: HazardIn, before: HazardIn): Command {
  const apply = async (h: HazardIn) => {
    await write(ctx, HAZARDS, (plan, revision) => ctx.api.updateHazard(plan, id, h, revision));
  };
  return { label: "edit hazard", run: () => apply(next), undo: () => apply(before) };
}

export function deleteHazard(ctx: AppContext, id: number, before: HazardIn): Command {
  let current = id; // undo adds it again, and the server gives it a new id
  return {
    label: "delete hazard",
    run: async () => { await deleteOne(ctx, current); },
    undo: async () => { current = (await addOne(ctx, before)).hazard.id; },
  };
}

type SettingsAndRover = { settings: PlanSettings; rover: string };

/** Change the plan's settings and rover preset (undo restores the previous ones). */
export function editSettings(ctx: AppContext, next: SettingsAndRover): Command {
  const plan = ctx.store.get().view!.plan;
  const before = { settings: plan.settings, rover: typeof plan.rover === "string" ? plan.rover : plan.rover.key };
  const apply = async (value: SettingsAndRover) => {
    // The answer is the plan itself; the hazards do not change with the settings.
    await write(ctx, NOT_HAZARDS, (id, revision) => ctx.api.updatePlan(id, value, revision), (plan) => ({ plan }));
  };
  return { label: "settings", run: () => apply(next), undo: () => apply(before) };
}

/** Add every hazard of a file; undo deletes the hazards it added (the server gives them new ids). */
export function importHazards(ctx: AppContext, file: File, onDone: (count: number) => void): Command {
  let added: number[] = [];
  return {
    label: "import hazards",
    run: async () => {
      const before = new Set(ctx.store.get().view!.hazards.map((h) => h.id));
      const r = await write(ctx, HAZARDS, (plan, revision) => ctx.api.importPoints(plan, "hazards", file, revision));
      added = ctx.store.get().view!.hazards.filter((h) => !before.has(h.id)).map((h) => h.id);
      onDone(r.count);
    },
    undo: async () => {
      // One revision per deletion; the list and the simulation are fetched once, after the last.
      for (const id of added) await write(ctx, LATER, (plan, revision) => ctx.api.deleteHazard(plan, id, revision));
      await refresh(ctx.api, ctx.store, HAZARDS);
    },
  };
}

/** Replace the waypoints by a file's; undo puts the previous list back. */
export function importWaypoints(ctx: AppContext, file: File, onDone: (count: number) => void): Command {
  let before: Point[] = [];
  return {
    label: "import waypoints",
    run: async () => {
      before = ctx.store.get().view!.waypoints;
      // The file's waypoints are the server's reading of it: its answer carries them, not guessed here.
      const r = await write(ctx, NOT_HAZARDS, (plan, revision) => ctx.api.importPoints(plan, "waypoints", file, revision),
        (answer) => ({ waypoints: answer.waypoints }));
      onDone(r.count);
    },
    undo: () => setWaypoints(ctx, before),
  };
}
