// The plans the user can see, and the New plan form (a synthetic, an existing or an uploaded
// terrain). What the list says and where a refusal goes are state/planList.ts; this is the DOM and
// its wiring.
import { type Api, ApiError, errorMessage, type Plan, type TerrainOut } from "../api/client";
import { uploadTerrain } from "../api/upload";
import type { AppContext } from "../state/context";
import { KeptUpload, type PlanField, PlanCatalogue, planLine, refusedField, SYNTHETIC, type TerrainAction, terrainActionError,
  terrainChoices, terrainNote } from "../state/planList";
import { el, field, Panel } from "../ui/dom";

// Hints for the file pickers only; the server decides what it can open and says why not.
const DEM_TYPES = ".tif,.tiff,.img,.cub";
const ORTHO_TYPES = ".tif,.tiff,.jp2,.png,.jpg,.jpeg";
const POLL_MS = 1500;

/** A radio button with its label, for the terrain choice. */
function choice(group: string, value: string, label: string, checked: boolean): { row: HTMLElement; input: HTMLInputElement } {
  const input = el("input", { type: "radio", name: group, value });
  input.checked = checked;
  return { row: el("label", { class: "choice" }, input, ` ${label}`), input };
}

/** The New plan form: its inputs, its fields by name, and the terrain choice showing only its own inputs. */
function newPlanForm() {
  const inputs = {
    name: el("input", { type: "text", required: "", maxlength: "200" }),
    seed: el("input", { type: "number", min: "0", step: "1", value: "1" }),
    dem: el("input", { type: "file", accept: DEM_TYPES }), ortho: el("input", { type: "file", accept: ORTHO_TYPES }),
    rover: el("select", {}), existing: el("select", {}),
  };
  const fields = { name: field("Plan name", inputs.name), existing: field("Existing terrain", inputs.existing),
    seed: field("Terrain seed", inputs.seed), dem: field("DEM file", inputs.dem),
    ortho: field("Orthoimage (optional)", inputs.ortho), rover: field("Rover", inputs.rover) };
  const group = `terrain-${Math.random().toString(36).slice(2, 9)}`;
  const kinds = { synthetic: choice(group, "synthetic", "Synthetic", true), existing: choice(group, "existing", "Existing", false),
    upload: choice(group, "upload", "Upload a DEM", false) };
  const terrainKind = el("fieldset", { class: "terrain-kind" }, el("legend", {}, "Terrain"),
    ...Object.values(kinds).map((k) => k.row));
  // Shown only while files are being sent; its value is the fraction of the request body sent.
  const progress = el("progress", { "aria-label": "Upload progress", max: "1", value: "0" });
  progress.hidden = true;
  const create = el("button", { type: "submit" }, "Create plan");
  const form = el("form", { class: "card", "aria-label": "New plan" }, el("h2", {}, "New plan"), fields.name.row,
    terrainKind, fields.seed.row, fields.existing.row, fields.dem.row, fields.ortho.row, progress, fields.rover.row, create);
  const kind = () => (kinds.upload.input.checked ? "upload" : kinds.existing.input.checked ? "existing" : "synthetic");
  const showKind = () => {
    fields.seed.row.hidden = kind() !== "synthetic";
    fields.existing.row.hidden = kind() !== "existing";
    fields.dem.row.hidden = fields.ortho.row.hidden = kind() !== "upload";
    inputs.dem.required = kind() === "upload"; // a hidden required input would block the synthetic form
  };
  showKind();
  terrainKind.addEventListener("change", showKind);
  return { form, inputs, fields, progress, create, kind };
}

/** A plan's item in the list, with its terrain's state and action while that is not ready. */
function planItem(p: Plan, terrain: TerrainOut | undefined, act: (t: TerrainOut, what: TerrainAction) => void): HTMLElement {
  const note = terrainNote(terrain);
  const extra: HTMLElement[] = [];
  if (note && terrain) {
    extra.push(el("span", { class: `terrain-${terrain.status}`, "data-testid": "terrain-status", role: "status" }, note.text));
    if (note.progress !== null) {
      extra.push(el("progress", { max: "1", value: String(note.progress), "aria-label": `Preparation of ${terrain.name}` }));
    }
    if (note.action) {
      const { what, label, text } = note.action;
      const b = el("button", { type: "button", class: "inline", "aria-label": label }, text);
      b.addEventListener("click", () => act(terrain, what));
      extra.push(b);
    }
  }
  return el("li", {}, el("a", { href: `#/plans/${p.id}` }, el("strong", {}, p.name)), planLine(p, terrain), ...extra);
}

/** The chosen files' terrain: uploaded with ``progress`` showing how far it got, or kept from a failed try. */
async function uploadChosen(api: Api, inputs: { dem: HTMLInputElement; ortho: HTMLInputElement }, progress: HTMLProgressElement,
  kept: KeptUpload): Promise<TerrainOut> {
  const dem = inputs.dem.files?.[0];
  if (!dem) throw new ApiError(0, "missing", "choose a DEM file", "dem");
  const ortho = inputs.ortho.files?.[0] ?? null;
  const before = kept.of(dem, ortho);
  if (before) return before;
  progress.value = 0;
  progress.hidden = false;
  try { // the terrain is named after its DEM file, which is how people recognise it in the plan list
    const terrain = await uploadTerrain(api, { name: dem.name, dem, ortho }, (fraction) => { progress.value = fraction; });
    kept.keep(dem, ortho, terrain);
    return terrain;
  } finally {
    progress.hidden = true;
  }
}

/** The plan list and the New plan form; ``refresh`` lists the plans again (after an import elsewhere on the page). */
export function mountPlanList(root: HTMLElement, { api }: AppContext): Panel & { refresh(): void } {
  const list = el("ul", { class: "plans", "aria-label": "Plans" });
  const listMessage = el("p", { class: "error", role: "alert" });
  const section = el("section", { "aria-label": "Plan list", class: "card" }, el("h2", {}, "Plans"), list, listMessage);
  const { form, inputs, fields, progress, create, kind } = newPlanForm();
  root.replaceChildren(section, form);
  const catalogue = new PlanCatalogue();
  const kept = new KeptUpload();
  let alive = true;
  let polling: number | undefined;

  const render = () => {
    const chosen = inputs.existing.value; // the Existing choice is kept as chosen across refreshes
    const usable = terrainChoices(catalogue.terrains);
    inputs.existing.replaceChildren(...usable.map((t) => el("option", { value: t.value }, t.label)));
    if (usable.some((t) => t.value === chosen)) inputs.existing.value = chosen;
    list.replaceChildren(...catalogue.plans.map((p) => planItem(p, catalogue.terrain(p.terrain_id), act)));
    poll();
  };
  /** Every POLL_MS, each preparing terrain again, until none is left preparing. */
  const poll = () => {
    const preparing = catalogue.preparing;
    if (polling !== undefined || preparing.length === 0) return;
    polling = window.setTimeout(() => {
      polling = undefined;
      Promise.all(preparing.map((t) => api.terrain(t.id))).then((fresh) => {
        if (alive) { catalogue.update(fresh); render(); }
      }, () => { if (alive) poll(); });
    }, POLL_MS);
  };
  const act = async (t: TerrainOut, what: TerrainAction) => {
    listMessage.textContent = "";
    try {
      if (what === "cancel" && t.job_id != null) await api.cancelJob(t.job_id);
      else await api.startJob({ kind: "prepare_terrain", terrain_id: t.id });
      const fresh = await api.terrain(t.id);
      if (alive) { catalogue.update([fresh]); render(); }
    } catch (e) {
      listMessage.textContent = terrainActionError(e, t, what);
    }
  };
  const refresh = async () => {
    const [plans, terrains] = await Promise.all([api.plans(), api.terrains()]);
    if (alive) { catalogue.set(plans, terrains); render(); }
  };
  api.rovers().then((rovers) => {
    inputs.rover.replaceChildren(...rovers.map((r) => el("option", { value: r.key }, `${r.name} (${r.key})`)));
  });
  void refresh();

  const terrain = async (): Promise<TerrainOut> => {
    if (kind() === "upload") return uploadChosen(api, inputs, progress, kept);
    if (kind() === "existing") return catalogue.terrain(Number(inputs.existing.value)) ?? api.terrain(Number(inputs.existing.value));
    return catalogue.synthetic(Number(inputs.seed.value)) ?? api.createSynthetic(Number(inputs.seed.value), SYNTHETIC.sizeM);
  };
  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    for (const k of ["name", "seed", "dem", "ortho", "rover"] as PlanField[]) fields[k].error.textContent = "";
    create.disabled = true;
    let stage: "terrain" | "plan" = "terrain";
    const upload = kind() === "upload";
    try {
      const t = await terrain();
      stage = "plan";
      await api.createPlan(inputs.name.value, t.id, inputs.rover.value);
      kept.clear();
      inputs.name.value = inputs.dem.value = inputs.ortho.value = "";
      await refresh();
    } catch (e) {
      fields[refusedField(e, stage, upload)].error.textContent = errorMessage(e);
    } finally {
      create.disabled = false;
    }
  });
  return { refresh: () => void refresh(), dispose: () => { alive = false; window.clearTimeout(polling); section.remove(); form.remove(); } };
}
