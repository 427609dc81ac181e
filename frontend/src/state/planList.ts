// The plan list and its New plan form, apart from their DOM (tests/planList.test.ts): what a plan's
// line says, how a terrain still being prepared shows and what may be done with it, which terrains
// a plan can be made on, which synthetic terrain a seed reuses, an upload kept for a retry, and next
// to which field a refusal is shown. panels/planList.ts wires them.
import { ApiError, errorMessage, type Plan, type TerrainOut } from "../api/client";

/** The New plan form's synthetic terrain: 100 m at the server's default 0.1 m cells. */
export const SYNTHETIC = { sizeM: 100, cellSize: 0.1 };

/** The plans shown and the terrains they are on (kept by id: a terrain's newer state replaces its older). */
export class PlanCatalogue {
  plans: Plan[] = [];
  private byId = new Map<number, TerrainOut>();

  /** A fresh listing: these plans, these terrains. */
  set(plans: Plan[], terrains: TerrainOut[]): void {
    this.plans = plans;
    this.byId = new Map(terrains.map((t) => [t.id, t]));
  }

  /** Newer states of some terrains (a poll, an action's answer). */
  update(terrains: TerrainOut[]): void {
    for (const t of terrains) this.byId.set(t.id, t);
  }

  terrain(id: number): TerrainOut | undefined {
    return this.byId.get(id);
  }

  get terrains(): TerrainOut[] {
    return [...this.byId.values()];
  }

  /** The terrains still being prepared: polled until none is left. */
  get preparing(): TerrainOut[] {
    return this.terrains.filter((t) => t.status === "preparing");
  }

  /** The synthetic terrain of ``seed`` that exists already (its files are prepared), if any. */
  synthetic(seed: number): TerrainOut | undefined {
    return this.terrains.find((t) => t.kind === "synthetic" && t.status !== "failed" && t.params.seed === seed
      && t.params.size_m === SYNTHETIC.sizeM && t.params.cell_size === SYNTHETIC.cellSize);
  }
}

/** A plan's line after its name: its rover, its terrain's name (or id), its revision. */
export function planLine(p: Plan, terrain: TerrainOut | undefined): string {
  return ` — ${typeof p.rover === "string" ? p.rover : p.rover.key}`
    + ` on ${terrain?.name ?? `terrain ${p.terrain_id}`}, revision ${p.revision}`;
}

export type TerrainAction = "cancel" | "again";

/**
 * How a plan's terrain that is not ready shows (null: it is ready): what it says, its progress
 * while preparing, and the action offered. A preparation is a job (docs/design.md §8.7): whoever
 * added the terrain may cancel it, a planner may run a failed or cancelled one again.
 */
export function terrainNote(t: TerrainOut | undefined): {
  text: string; progress: number | null; action: { what: TerrainAction; label: string; text: string } | null } | null {
  if (!t || t.status === "ready") return null;
  if (t.status === "preparing") {
    return { text: ` — terrain preparing ${Math.round(t.progress * 100)} %`, progress: t.progress,
      action: t.job_id != null ? { what: "cancel", label: `Cancel preparation of ${t.name}`, text: "Cancel" } : null };
  }
  return { text: ` — terrain preparation failed: ${t.error ?? "unknown error"}`, progress: null,
    action: { what: "again", label: `Prepare ${t.name} again`, text: "Prepare again" } };
}

/** Why a terrain's action was refused, in the list's words. */
export function terrainActionError(e: unknown, t: TerrainOut, what: TerrainAction): string {
  return e instanceof ApiError && e.status === 404 && what === "cancel"
    ? `Only whoever added ${t.name}, or an admin, can cancel its preparation.` : errorMessage(e);
}

/** The terrains a plan can be made on now, for the Existing choice, as option values and labels. */
export function terrainChoices(terrains: TerrainOut[]): { value: string; label: string }[] {
  return terrains.filter((t) => t.status !== "failed").map((t) => ({ value: String(t.id),
    label: `${t.name} (${t.kind}${t.status === "preparing" ? ", preparing" : ""})` }));
}

/**
 * The terrain from an upload whose plan could not be created (say, a refused plan name): trying
 * again with the same files reuses it instead of uploading, and storing, the same DEM twice.
 */
export class KeptUpload {
  private kept: { dem: File; ortho: File | null; terrain: TerrainOut } | null = null;

  /** The terrain already uploaded from these very files, if any. */
  of(dem: File, ortho: File | null): TerrainOut | null {
    return this.kept && this.kept.dem === dem && this.kept.ortho === ortho ? this.kept.terrain : null;
  }

  keep(dem: File, ortho: File | null, terrain: TerrainOut): void {
    this.kept = { dem, ortho, terrain };
  }

  /** The plan was created: the next upload is a new one. */
  clear(): void {
    this.kept = null;
  }
}

export type PlanField = "name" | "seed" | "dem" | "ortho" | "rover";

/**
 * The field a refusal to create a plan is shown next to. While the terrain was uploaded: the
 * orthoimage's, else the DEM's (the terrain is named after the DEM file, so "name" is the DEM's
 * too), or, for what is not about the files (a role that may not upload), the form's first field.
 * Otherwise the field the server names (seed, rover), else the plan name.
 */
export function refusedField(e: unknown, stage: "terrain" | "plan", upload: boolean): PlanField {
  const field = e instanceof ApiError ? e.field : undefined;
  if (stage === "terrain" && upload) {
    if (!(e instanceof ApiError)) return "dem";
    if (field === "ortho") return "ortho";
    return field === "dem" || field === "name" || field === "body" || e.status === 0 ? "dem" : "name";
  }
  return field === "seed" ? "seed" : field === "rover" ? "rover" : "name";
}
