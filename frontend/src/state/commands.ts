// Every change to a plan is a command (state/history.ts), so undo and redo come for free. Each goes
// through ``write`` (state/planWrites.ts), based on the version of what it changes that this user has
// seen (state/written.ts): a colleague's later change to the same object is never overwritten
// silently (it becomes a conflict choice), and undo never reverts anything of theirs.
import type { Hazard, HazardIn, PlanSettings } from "../api/client";
import type { PlanContext } from "./context";
import type { Point } from "./geometry";
import type { Command } from "./history";
import { removeHazard, upsertHazard } from "./merge";
import { write } from "./planWrites";

/** A stored hazard as the input that would recreate it (for undo, and for a drag's draft). */
export const hazardIn = (h: Hazard): HazardIn => ({ x: h.x, y: h.y, z: h.z, radius: h.radius, comment: h.comment,
  source: h.source === "auto" ? "auto" : "manual" });

/**
 * Change the waypoint list; ``change`` sees the list as it is when the command runs (so a change queued
 * behind a colleague's lands on their list). A drag passes ``shownBefore``, the list before the drag
 * began, and ``versionBefore``, its version: undo goes back past the whole drag, and a colleague's
 * change during the drag is a conflict, not overwritten.
 */
export function editWaypoints(ctx: PlanContext, change: (current: Point[]) => Point[], shownBefore?: Point[],
  versionBefore?: number): Command {
  let before: Point[] = [];
  let after: Point[] | null = null;
  return {
    label: "waypoints",
    run: async () => {
      const view = ctx.store.get().view!;
      const first = after === null;
      before = first ? shownBefore ?? view.waypoints : before;
      after = after ?? change(before);
      const seen = first ? versionBefore ?? view.waypointsVersion : 0;
      await setWaypoints(ctx, after, seen, first ? "waypoints" : "redo waypoints");
    },
    undo: () => setWaypoints(ctx, before, 0, "undo waypoints"),
  };
}

async function setWaypoints(ctx: PlanContext, list: Point[], seen: number, label: string): Promise<void> {
  const w = ctx.written;
  await write(ctx, { label, version: Math.max(seen, w.waypoints), mine: { waypoints: list },
    send: (plan, v) => ctx.api.setWaypoints(plan, list, v!),
    shown: (answer) => { w.waypoints = answer.revision; return { waypoints: answer.waypoints, waypointsVersion: answer.revision }; } });
}

const addOne = (ctx: PlanContext, key: number | null, h: HazardIn, label: string) =>
  write(ctx, { label, version: null, mine: h, send: (plan) => ctx.api.addHazard(plan, h),
    shown: (answer, view) => {
      ctx.written.wroteHazard(key ?? answer.hazard.id, answer.hazard);
      return { hazards: upsertHazard(view.hazards, answer.hazard) };
    } });

/** Hazard ``key`` as it is now (its id after any undo re-added it) and the version to base a step on. */
function based(ctx: PlanContext, key: number, seen: number): { id: number; version: number } {
  const mine = ctx.written.hazard(key);
  return { id: mine?.id ?? key, version: Math.max(seen, mine?.version ?? 0) };
}

const updateOne = (ctx: PlanContext, key: number, h: HazardIn, seen: number, label: string) => {
  const { id, version } = based(ctx, key, seen);
  return write(ctx, { label, version, mine: h, send: (plan, v) => ctx.api.updateHazard(plan, id, h, v!),
    shown: (answer, view) => {
      ctx.written.wroteHazard(key, answer.hazard);
      return { hazards: upsertHazard(view.hazards, answer.hazard) };
    } });
};

const deleteOne = (ctx: PlanContext, key: number, seen: number, label: string) => {
  const { id, version } = based(ctx, key, seen);
  return write(ctx, { label, version, mine: null, send: (plan, v) => ctx.api.deleteHazard(plan, id, v!),
    shown: (_answer, view) => ({ hazards: removeHazard(view.hazards, id) }) });
};

export function addHazard(ctx: PlanContext, hazard: HazardIn): Command {
  let key: number | null = null;
  return {
    label: "add hazard",
    run: async () => { key ??= (await addOne(ctx, key, hazard, "add hazard")).hazard.id; },
    undo: async () => { await deleteOne(ctx, key!, 0, "undo add hazard"); },
  };
}

/** Change hazard ``id`` from ``before`` (at ``version``, as the user saw it) to ``next``. */
export function editHazard(ctx: PlanContext, id: number, next: HazardIn, before: HazardIn, version: number): Command {
  const key = ctx.written.key(id);
  let seen = version; // the first run only: later steps follow what this user wrote
  const apply = async (h: HazardIn, label: string) => {
    await updateOne(ctx, key, h, seen, label);
    seen = 0;
  };
  return { label: "edit hazard", run: () => apply(next, "edit hazard"), undo: () => apply(before, "undo edit hazard") };
}

export function deleteHazard(ctx: PlanContext, id: number, before: HazardIn, version: number): Command {
  const key = ctx.written.key(id); // undo adds it again, and the server gives it a new id
  let seen = version;
  return {
    label: "delete hazard",
    run: async () => { await deleteOne(ctx, key, seen, "delete hazard"); seen = 0; },
    undo: async () => { await addOne(ctx, key, before, "undo delete hazard"); },
  };
}

type SettingsAndRover = { settings: PlanSettings; rover: string };

/** Change the plan's settings and rover preset (undo restores the previous ones). */
export function editSettings(ctx: PlanContext, next: SettingsAndRover): Command {
  const plan = ctx.store.get().view!.plan;
  const rover = typeof plan.rover === "string" ? plan.rover : plan.rover.key;
  const before = { settings: plan.settings, rover };
  // Based on the plan as shown: a revision at which both its settings and its rover were read.
  const seen = Math.max(plan.settings_version, plan.version);
  const apply = async (value: SettingsAndRover, label: string) => {
    // The rover only when it changes: it is another object (the plan's name and rover) than the settings.
    const patch = value.rover === rover && next.rover === rover ? { settings: value.settings } : value;
    const w = ctx.written;
    await write(ctx, { label, version: Math.max(seen, w.settings), mine: patch,
      send: (id, v) => ctx.api.updatePlan(id, patch, v!),
      shown: (answer) => { w.settings = answer.revision; return { plan: answer }; } });
  };
  return { label: "settings", run: () => apply(next, "settings"), undo: () => apply(before, "undo settings") };
}

/** Add every hazard of a file; undo deletes the hazards it added (the server gives them new ids). */
export function importHazards(ctx: PlanContext, file: File, onDone: (count: number) => void): Command {
  let added: number[] = [];
  return {
    label: "import hazards",
    run: async () => {
      const r = await write(ctx, { label: "import hazards", version: null, mine: null,
        send: (plan) => ctx.api.importPoints(plan, "hazards", file, null),
        shown: (answer, view) => ({ hazards: (answer.hazards ?? []).reduce(upsertHazard, view.hazards) }) });
      for (const h of r.hazards ?? []) ctx.written.wroteHazard(h.id, h);
      added = (r.hazards ?? []).map((h) => h.id);
      onDone(r.count);
    },
    undo: async () => {
      for (const key of added) await deleteOne(ctx, key, 0, "undo import hazards");
    },
  };
}

/** Replace the waypoints by a file's; undo puts the previous list back. */
export function importWaypoints(ctx: PlanContext, file: File, onDone: (count: number) => void): Command {
  let before: Point[] = [];
  return {
    label: "import waypoints",
    run: async () => {
      const view = ctx.store.get().view!;
      before = view.waypoints;
      const w = ctx.written;
      // The file's waypoints are the server's reading of it: its answer carries them, not guessed here.
      const r = await write(ctx, { label: "import waypoints", version: Math.max(view.waypointsVersion, w.waypoints),
        mine: null, send: (plan, v) => ctx.api.importPoints(plan, "waypoints", file, v),
        shown: (answer) => {
          w.waypoints = answer.revision;
          return { waypoints: answer.waypoints ?? [], waypointsVersion: answer.revision };
        } });
      onDone(r.count);
    },
    undo: () => setWaypoints(ctx, before, 0, "undo import waypoints"),
  };
}
