import { ApiError, errorMessage, Plan, TerrainOut } from "../api/client";
import { uploadTerrain } from "../api/upload";
import type { AppContext } from "../state/context";
import { el, field, Panel } from "../ui/dom";

// The New plan form's synthetic terrain: 100 m at the server's default 0.1 m cells.
const SYNTHETIC = { sizeM: 100, cellSize: 0.1 };

// Hints for the file pickers only; the server decides what it can open and says why not.
const DEM_TYPES = ".tif,.tiff,.img,.cub";
const ORTHO_TYPES = ".tif,.tiff,.jp2,.png,.jpg,.jpeg";

type Field = { row: HTMLElement; error: HTMLElement };

/** A radio button with its label, for the terrain choice. */
function choice(group: string, value: string, label: string, checked: boolean): { row: HTMLElement; input: HTMLInputElement } {
  const input = el("input", { type: "radio", name: group, value });
  input.checked = checked;
  return { row: el("label", { class: "choice" }, input, ` ${label}`), input };
}

/**
 * The plans the user can see, and a form to create one on a synthetic or an uploaded terrain;
 * ``refresh`` lists them again (after a plan was imported elsewhere on the page).
 */
export function mountPlanList(root: HTMLElement, { api }: AppContext): Panel & { refresh(): void } {
  const list = el("ul", { class: "plans", "aria-label": "Plans" });
  const name = el("input", { type: "text", required: "", maxlength: "200" });
  const seed = el("input", { type: "number", min: "0", step: "1", value: "1" });
  const dem = el("input", { type: "file", accept: DEM_TYPES });
  const ortho = el("input", { type: "file", accept: ORTHO_TYPES });
  const rover = el("select", {});
  const existing = el("select", {});
  const nameField = field("Plan name", name);
  const existingField = field("Existing terrain", existing);
  const seedField = field("Terrain seed", seed);
  const demField = field("DEM file", dem);
  const orthoField = field("Orthoimage (optional)", ortho);
  const roverField = field("Rover", rover);
  const group = `terrain-${Math.random().toString(36).slice(2, 9)}`;
  const synthetic = choice(group, "synthetic", "Synthetic", true);
  const reused = choice(group, "existing", "Existing", false);
  const uploaded = choice(group, "upload", "Upload a DEM", false);
  const terrainKind = el("fieldset", { class: "terrain-kind" }, el("legend", {}, "Terrain"), synthetic.row, reused.row,
    uploaded.row);
  // Shown only while files are being sent; its value is the fraction of the request body sent.
  const progress = el("progress", { "aria-label": "Upload progress", max: "1", value: "0" });
  progress.hidden = true;
  const create = el("button", { type: "submit" }, "Create plan");
  const form = el("form", { class: "card", "aria-label": "New plan" }, el("h2", {}, "New plan"), nameField.row,
    terrainKind, seedField.row, existingField.row, demField.row, orthoField.row, progress, roverField.row, create);
  const listMessage = el("p", { class: "error", role: "alert" });
  const section = el("section", { "aria-label": "Plan list", class: "card" }, el("h2", {}, "Plans"), list, listMessage);
  root.replaceChildren(section, form);
  let alive = true;
  // The terrain from an upload whose plan could not be created (say, a refused plan name): trying
  // again with the same files reuses it instead of uploading, and storing, the same DEM twice.
  let pending: { dem: File; ortho: File | null; terrain: TerrainOut } | null = null;

  const isUpload = () => uploaded.input.checked;
  const showKind = () => {
    seedField.row.hidden = !synthetic.input.checked;
    existingField.row.hidden = !reused.input.checked;
    demField.row.hidden = orthoField.row.hidden = !isUpload();
    // A hidden required input would block the synthetic form, so "required" follows the choice.
    dem.required = isUpload();
  };
  showKind();
  terrainKind.addEventListener("change", showKind);

  // Terrains still being prepared (or failed) are shown with their state; preparing ones are polled.
  let terrainsById = new Map<number, TerrainOut>();
  let plansShown: Plan[] = [];
  let polling: number | undefined;
  const terrainState = (t: TerrainOut | undefined) => {
    if (!t || t.status === "ready") return [];
    const text = t.status === "preparing"
      ? ` — terrain preparing ${Math.round(t.progress * 100)} %`
      : ` — terrain preparation failed: ${t.error ?? "unknown error"}`;
    const bar = t.status === "preparing"
      ? [el("progress", { max: "1", value: String(t.progress), "aria-label": `Preparation of ${t.name}` })] : [];
    // A preparation is a job (docs/design.md §8.7): whoever added the terrain may cancel it, a planner
    // may run a failed or cancelled one again.
    const action = t.status === "preparing" && t.job_id != null
      ? button(`Cancel preparation of ${t.name}`, "Cancel", () => onTerrain(t, "cancel"))
      : t.status === "failed" ? button(`Prepare ${t.name} again`, "Prepare again", () => onTerrain(t, "again")) : null;
    return [el("span", { class: `terrain-${t.status}`, "data-testid": "terrain-status", role: "status" }, text), ...bar,
      ...(action ? [action] : [])];
  };
  const button = (label: string, text: string, onClick: () => void) => {
    const b = el("button", { type: "button", class: "inline", "aria-label": label }, text);
    b.addEventListener("click", onClick);
    return b;
  };
  const onTerrain = async (t: TerrainOut, what: "cancel" | "again") => {
    listMessage.textContent = "";
    try {
      if (what === "cancel" && t.job_id != null) await api.cancelJob(t.job_id);
      else await api.startJob({ kind: "prepare_terrain", terrain_id: t.id });
      const fresh = await api.terrain(t.id);
      if (!alive) return;
      terrainsById.set(fresh.id, fresh);
      render(plansShown, [...terrainsById.values()]);
    } catch (e) {
      listMessage.textContent = e instanceof ApiError && e.status === 404 && what === "cancel"
        ? `Only whoever added ${t.name}, or an admin, can cancel its preparation.`
        : errorMessage(e);
    }
  };
  const render = (plans: Plan[], terrains: TerrainOut[]) => {
    plansShown = plans;
    terrainsById = new Map(terrains.map((t) => [t.id, t]));
    showTerrains(terrains);
    list.replaceChildren(
      ...plans.map((p) =>
        el("li", {}, el("a", { href: `#/plans/${p.id}` }, el("strong", {}, p.name)),
          ` — ${typeof p.rover === "string" ? p.rover : p.rover.key}`,
          ` on ${terrainsById.get(p.terrain_id)?.name ?? `terrain ${p.terrain_id}`}, revision ${p.revision}`,
          ...terrainState(terrainsById.get(p.terrain_id)))),
    );
    schedulePoll();
  };
  /** Every 1.5 s, GET each preparing terrain until none is left preparing. */
  const schedulePoll = () => {
    const preparing = [...terrainsById.values()].filter((t) => t.status === "preparing");
    if (polling !== undefined || preparing.length === 0) return;
    polling = window.setTimeout(async () => {
      polling = undefined;
      try {
        const fresh = await Promise.all(preparing.map((t) => api.terrain(t.id)));
        if (!alive) return;
        for (const t of fresh) terrainsById.set(t.id, t);
        render(plansShown, [...terrainsById.values()]);
      } catch {
        if (alive) schedulePoll();
      }
    }, 1500);
  };
  /** The terrains a plan can be made on now, for the Existing choice (kept as chosen across refreshes). */
  const showTerrains = (terrains: TerrainOut[]) => {
    const chosen = existing.value;
    const usable = terrains.filter((t) => t.status !== "failed");
    existing.replaceChildren(...usable.map((t) => el("option", { value: String(t.id) },
      `${t.name} (${t.kind}${t.status === "preparing" ? ", preparing" : ""})`)));
    if (usable.some((t) => String(t.id) === chosen)) existing.value = chosen;
  };
  /** The synthetic terrain of this seed: an identical one if it exists (its files are prepared already), else a new one. */
  const syntheticTerrain = async (seedValue: number): Promise<TerrainOut> => {
    const same = [...terrainsById.values()].find((t) => t.kind === "synthetic" && t.status !== "failed"
      && t.params.seed === seedValue && t.params.size_m === SYNTHETIC.sizeM && t.params.cell_size === SYNTHETIC.cellSize);
    return same ?? api.createSynthetic(seedValue, SYNTHETIC.sizeM);
  };
  const refresh = async () => {
    const [plans, terrains] = await Promise.all([api.plans(), api.terrains()]);
    if (alive) render(plans, terrains);
  };

  api.rovers().then((rovers) => {
    rover.replaceChildren(...rovers.map((r) => el("option", { value: r.key }, `${r.name} (${r.key})`)));
  });
  refresh();

  /** The uploaded terrain, sending the chosen files with the progress bar showing how far it got. */
  const uploadChosen = async (): Promise<TerrainOut> => {
    const demFile = dem.files?.[0];
    if (!demFile) throw new ApiError(0, "missing", "choose a DEM file", "dem");
    const orthoFile = ortho.files?.[0] ?? null;
    if (pending && pending.dem === demFile && pending.ortho === orthoFile) return pending.terrain;
    progress.value = 0;
    progress.hidden = false;
    try {
      // The terrain is named after its DEM file, which is how people recognise it in the plan list.
      const terrain = await uploadTerrain(api, { name: demFile.name, dem: demFile, ortho: orthoFile },
        (fraction) => { progress.value = fraction; });
      pending = { dem: demFile, ortho: orthoFile, terrain };
      return terrain;
    } finally {
      progress.hidden = true;
    }
  };

  /** The field an upload's refusal is about; the terrain's name is the DEM file's name, so "name" is the DEM's too. */
  const uploadErrorField = (e: unknown): Field => {
    if (!(e instanceof ApiError)) return demField;
    if (e.field === "ortho") return orthoField;
    if (e.field === "dem" || e.field === "name" || e.field === "body" || e.status === 0) return demField;
    return nameField; // not about the files (e.g. a role that may not upload): next to the form's first field
  };

  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    for (const f of [nameField, seedField, demField, orthoField, roverField]) f.error.textContent = "";
    create.disabled = true;
    let stage: "terrain" | "plan" = "terrain";
    const upload = isUpload();
    try {
      const terrain = upload ? await uploadChosen()
        : reused.input.checked ? terrainsById.get(Number(existing.value)) ?? await api.terrain(Number(existing.value))
        : await syntheticTerrain(Number(seed.value));
      stage = "plan";
      await api.createPlan(name.value, terrain.id, rover.value);
      pending = null;
      name.value = "";
      dem.value = ortho.value = "";
      await refresh();
    } catch (e) {
      const target = stage === "terrain" && upload ? uploadErrorField(e)
        : e instanceof ApiError && e.field === "seed" ? seedField
        : e instanceof ApiError && e.field === "rover" ? roverField : nameField;
      target.error.textContent = errorMessage(e);
    } finally {
      create.disabled = false;
    }
  });
  return {
    refresh: () => void refresh(),
    dispose: () => {
      alive = false;
      window.clearTimeout(polling);
      section.remove();
      form.remove();
    },
  };
}
