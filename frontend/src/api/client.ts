// The only module that calls fetch. Types come from the generated OpenAPI schema.
import { ARROW, fromArrow } from "./columns";
import type { components } from "./schema";

const BINARY = { accept: `${ARROW}, application/json;q=0.5` };

export type Schemas = components["schemas"];

export type Plan = Schemas["Plan"];
export type PlanSettings = Schemas["PlanSettings"];
export type TerrainOut = Schemas["TerrainOut"];
export type RoverGeometry = Schemas["RoverGeometry"];
export type Hazard = Schemas["Hazard"];
export type HazardIn = Schemas["HazardIn"];
export type Waypoint = Schemas["Waypoint"];
/** The simulation of a plan (its revision) or of a draft (POST /api/simulate: no revision). */
export type Simulation = Schemas["Simulation"];
/** A plan, its hazards, its waypoints and its simulation, all of one revision (one request). */
export type PlanState = Schemas["PlanState"];
export type SimulationSamples = Schemas["SimulationSamples"];
/** A hazard the terrain suggests (POST /api/plans/{id}/detect); not stored until accepted. */
export type Suggestion = Schemas["Suggestion"];
export type Thresholds = Schemas["Thresholds"];
/** A repaired route (POST /api/plans/{id}/repair); nothing changes until it is accepted. */
export type Proposal = Schemas["Proposal"];
export type JobOut = Schemas["JobOut"];
/** A plan's status: draft, approved (a revision, by whom), sent (a revision, its drive job), executed. */
export type PlanStatus = Schemas["PlanStatus"];
/** A plan's executed drive (docs/telemetry.md), with its columns, and compared with its plan. */
export type Drive = Schemas["Drive"];
export type DriveDetail = Schemas["DriveDetail"];
export type DriveComparison = Schemas["DriveComparison"];
/** The slip model of the plan's rover on its terrain, the predicted waypoints, the terrain's traverse. */
export type SlipFit = Schemas["SlipFit"];
export type Prediction = Schemas["Prediction"];
export type TraverseTrack = Schemas["TraverseTrack"];
/** The states a job ends in. */
export const ENDED: readonly string[] = ["done", "failed", "cancelled"];
export type Session = Schemas["Session"];
export type TilesInfo = Schemas["TilesInfo"];
/** An OGC TileMatrixSet (JSON, morecantile): the tile grids of the overhead and 3D views. */
export type TileMatrixSet = Schemas["TileMatrixSet"];
export type TileMatrix = Schemas["TileMatrix"];

/** Float32 heights of a pyramid level (a binary answer, its shape in headers: not in the schema). */
export interface Heights {
  z: Float32Array;
  rows: number;
  cols: number;
  cell: [number, number];
  origin: [number, number];
}

// One request per TileMatrixSet URL, shared by the overhead and the 3D views (the URL carries the
// terrain's content version, so its answer never changes); a failed one is asked again next time.
const tileMatrixSets = new Map<string, Promise<unknown>>();

/** ``load()`` once per TileMatrixSet ``url`` (api/ only: client.ts and heightTiles.ts). */
export function oneTileMatrixSet<T>(url: string, load: () => Promise<T>): Promise<T> {
  let answer = tileMatrixSets.get(url) as Promise<T> | undefined;
  if (!answer) {
    answer = load();
    tileMatrixSets.set(url, answer);
    answer.catch(() => { if (tileMatrixSets.get(url) === answer) tileMatrixSets.delete(url); });
  }
  return answer;
}

/** What the server's error body says: `{code, message, field}` and, for a 409, what changed. */
export type ErrorDetail = Schemas["ErrorDetail"];

/** A refused request, carrying the server's `{error: {code, message, field}}` (all of it in ``detail``). */
export class ApiError extends Error {
  constructor(
    readonly status: number,
    readonly code: string,
    message: string,
    readonly field?: string,
    readonly rows: { line: number; message: string; field?: string }[] = [], // a refused file's bad rows
    readonly detail: Partial<ErrorDetail> = {},
  ) {
    super(message);
  }
}

/** What to tell the user about a failed request: the server's message, or that it cannot be reached. */
export function errorMessage(e: unknown): string {
  return e instanceof ApiError ? e.message : "cannot reach the server";
}

/** A token request: its name, and its expiry unless it never expires (null). */
const tokenIn = (name: string, expiresInDays: number | null): Schemas["TokenIn"] =>
  ({ name, ...(expiresInDays === null ? {} : { expires_in_days: expiresInDays }) });

export class Api {
  private csrf: string | null = null;

  /** The session's CSRF token, for requests that cannot go through `request` (upload.ts needs XHR progress). */
  get csrfToken(): string | null {
    return this.csrf;
  }

  private async request<T>(method: string, path: string, body?: unknown, extra: Record<string, string> = {}): Promise<T> {
    const headers: Record<string, string> = { ...extra };
    const form = body instanceof FormData; // multipart: the browser writes the content type and boundary
    if (body !== undefined && !form) headers["content-type"] = "application/json";
    if (method !== "GET" && this.csrf) headers["x-csrf-token"] = this.csrf;
    const response = await fetch(path, {
      method,
      headers,
      body: body === undefined ? undefined : form ? body : JSON.stringify(body),
      credentials: "same-origin",
    });
    if (response.ok && response.headers.get("content-type")?.startsWith(ARROW)) {
      return fromArrow<T>(await response.arrayBuffer());
    }
    const text = await response.text();
    const data = text ? JSON.parse(text) : null;
    if (!response.ok) {
      const e = data?.error ?? {};
      throw new ApiError(response.status, e.code ?? "http_error", e.message ?? response.statusText, e.field, e.rows ?? [], e);
    }
    return data as T;
  }

  /**
   * A change to a plan, based on ``version`` of what it changes (If-Match: "v<version>"; null: a creation,
   * which needs none). Refused with 409 ``edit_conflict`` only if that object changed since, never merged.
   */
  private write<T>(method: string, path: string, version: number | null, body?: unknown): Promise<T> {
    return this.request<T>(method, path, body, version === null ? {} : { "if-match": `"v${version}"` });
  }

  async session(): Promise<Session | null> {
    try {
      const s = await this.request<Session>("GET", "/api/auth/session");
      this.csrf = s.csrf_token;
      return s;
    } catch (e) {
      if (e instanceof ApiError && e.status === 401) return null;
      throw e;
    }
  }

  async login(username: string, password: string): Promise<Session> {
    const s = await this.request<Session>("POST", "/api/auth/login", { username, password });
    this.csrf = s.csrf_token;
    return s;
  }

  async logout(): Promise<void> {
    await this.request("POST", "/api/auth/logout");
    this.csrf = null;
  }

  plans = () => this.request<Plan[]>("GET", "/api/plans");
  terrains = () => this.request<TerrainOut[]>("GET", "/api/terrains");
  // Accounts (docs/security.md): one's own password and tokens; an admin's users and plan members.
  changePassword = (current: string, next: string) =>
    this.request<Schemas["PasswordChanged"]>("POST", "/api/me/password", { current_password: current, new_password: next });
  myTokens = () => this.request<Schemas["Token"][]>("GET", "/api/me/tokens");
  createToken = (name: string, expiresInDays: number | null) =>
    this.request<Schemas["NewToken"]>("POST", "/api/me/tokens", tokenIn(name, expiresInDays));
  revokeToken = (id: number) => this.request<Schemas["Revoked"]>("DELETE", `/api/me/tokens/${id}`);
  users = () => this.request<Schemas["Account"][]>("GET", "/api/users");
  createUser = (username: string, password: string, role: string) =>
    this.request<Schemas["User"]>("POST", "/api/users", { username, password, role });
  changeUser = (username: string, change: Schemas["AccountChange"]) =>
    this.request<Schemas["Account"]>("PATCH", `/api/users/${encodeURIComponent(username)}`, change);
  issueToken = (username: string, name: string, expiresInDays: number | null) =>
    this.request<Schemas["IssuedToken"]>("POST", `/api/users/${encodeURIComponent(username)}/tokens`,
      tokenIn(name, expiresInDays));
  members = (planId: number) => this.request<Schemas["Member"][]>("GET", `/api/plans/${planId}/members`);
  setMember = (planId: number, username: string, role: string) =>
    this.request<Schemas["Member"]>("PUT", `/api/plans/${planId}/members/${encodeURIComponent(username)}`, { role });
  removeMember = (planId: number, username: string) =>
    this.request<Schemas["MemberRemoved"]>("DELETE", `/api/plans/${planId}/members/${encodeURIComponent(username)}`);
  rovers = () => this.request<RoverGeometry[]>("GET", "/api/rovers");
  createSynthetic = (seed: number, sizeM: number) =>
    this.request<TerrainOut>("POST", "/api/terrains/synthetic", { seed, size_m: sizeM, name: `Synthetic (seed ${seed})` });
  createPlan = (name: string, terrainId: number, rover: string) =>
    this.request<Plan>("POST", "/api/plans", { name, terrain_id: terrainId, rover });
  plan = (id: number) => this.request<Plan>("GET", `/api/plans/${id}`);
  terrain = (id: number) => this.request<TerrainOut>("GET", `/api/terrains/${id}`);
  hazards = (planId: number) => this.request<Hazard[]>("GET", `/api/plans/${planId}/hazards`);
  // The simulation's columns travel as an Arrow stream (api/columns.ts); JSON is the fallback of any server.
  simulation = (planId: number) =>
    this.request<Simulation>("GET", `/api/plans/${planId}/simulation`, undefined, BINARY);
  planState = (planId: number) => this.request<PlanState>("GET", `/api/plans/${planId}/state`, undefined, BINARY);
  /** The plan's changes, newest first (who, what, when, revision). */
  history = (planId: number) => this.request<Schemas["HistoryEntry"][]>("GET", `/api/plans/${planId}/history`);
  /** The plan as it was at ``revision``, with that state's simulation (read only). */
  planAt = (planId: number, revision: number) =>
    this.request<PlanState>("GET", `/api/plans/${planId}/revisions/${revision}`, undefined, BINARY);
  /** Make a past revision the plan's next one, based on the plan at ``version`` (refused if it changed since). */
  restore = (planId: number, fromRevision: number, version: number) =>
    this.write<Plan>("POST", `/api/plans/${planId}/restore`, version, { from_revision: fromRevision });
  addHazard = (planId: number, h: HazardIn) =>
    this.write<Schemas["HazardWrite"]>("POST", `/api/plans/${planId}/hazards`, null, h);
  updateHazard = (planId: number, id: number, h: HazardIn, version: number) =>
    this.write<Schemas["HazardWrite"]>("PUT", `/api/plans/${planId}/hazards/${id}`, version, h);
  deleteHazard = (planId: number, id: number, version: number) =>
    this.write<Schemas["Deleted"]>("DELETE", `/api/plans/${planId}/hazards/${id}`, version);
  setWaypoints = (planId: number, waypoints: Waypoint[], version: number) =>
    this.write<Schemas["Change"]>("PUT", `/api/plans/${planId}/waypoints`, version, { waypoints });
  updatePlan = (planId: number, patch: { settings?: PlanSettings; rover?: string }, version: number) =>
    this.write<Plan>("PATCH", `/api/plans/${planId}`, version, patch);
  /** Long work in the background (docs/design.md §8.7): 202 with the job; its progress arrives on the plan's socket. */
  startJob = (job: Schemas["SyntheticTerrainJob"] | Schemas["DetectJob"] | Schemas["RepairJob"]
    | Schemas["PrepareTerrainJob"]) =>
    this.request<Schemas["JobOut"]>("POST", "/api/jobs", job);
  job = (id: number) => this.request<Schemas["JobOut"]>("GET", `/api/jobs/${id}`);
  /** The plan's status (docs/approval.md); approving and sending name the revision reviewed, the current one. */
  planStatus = (planId: number) => this.request<PlanStatus>("GET", `/api/plans/${planId}/status`);
  approve = (planId: number, revision: number) =>
    this.request<PlanStatus>("POST", `/api/plans/${planId}/approval`, { revision });
  withdrawApproval = (planId: number) => this.request<PlanStatus>("DELETE", `/api/plans/${planId}/approval`);
  send = (planId: number, revision: number) =>
    this.request<Schemas["DriveSent"]>("POST", `/api/plans/${planId}/send`, { revision });
  /** The plan's executed drives (oldest first), one with its columns, one against its plan; Continue from here. */
  drives = (planId: number) => this.request<Drive[]>("GET", `/api/plans/${planId}/drives`);
  drive = (planId: number, id: number) => this.request<DriveDetail>("GET", `/api/plans/${planId}/drives/${id}`);
  driveComparison = (planId: number, id: number) =>
    this.request<DriveComparison>("GET", `/api/plans/${planId}/drives/${id}/comparison`);
  continueFrom = (planId: number, id: number, name?: string) =>
    this.request<Plan>("POST", `/api/plans/${planId}/drives/${id}/continue`, name ? { name } : {});
  slip = (planId: number) => this.request<SlipFit>("GET", `/api/plans/${planId}/slip`);
  prediction = (planId: number) => this.request<Prediction>("GET", `/api/plans/${planId}/prediction`);
  traverse = (terrainId: number) => this.request<TraverseTrack[]>("GET", `/api/terrains/${terrainId}/traverse`);
  cancelJob = (id: number) => this.request<Schemas["JobOut"]>("DELETE", `/api/jobs/${id}`);
  importPlan = (document: unknown) => this.request<Plan>("POST", "/api/plans/import", document);
  exportUrl = (planId: number, name: string) => `/api/plans/${planId}/export/${name}`;
  /** Add the hazards of a CSV or GeoJSON file (``version`` null), or replace the waypoints by a file's. */
  importPoints = (planId: number, what: "hazards" | "waypoints", file: File, version: number | null) => {
    const form = new FormData();
    form.append("file", file, file.name);
    return this.write<Schemas["ImportResult"]>(what === "hazards" ? "POST" : "PUT",
      `/api/plans/${planId}/${what}/import`, version, form);
  };

  /** The stateless simulation of a path that is not saved (e.g. while a waypoint is dragged). */
  simulate = (body: Schemas["SimulateIn"]) => this.request<Simulation>("POST", "/api/simulate", body, BINARY);
  imageUrl = (terrainId: number, maxSize = 2048) => `/api/terrains/${terrainId}/image?max_size=${maxSize}`;

  /** The terrain's TileMatrixSet (the URL comes from `TilesInfo.tms`); asked once per URL. */
  tileMatrixSet = (url: string) => oneTileMatrixSet(url, () => this.request<TileMatrixSet>("GET", url));

  /** The full-resolution height at (x, y) (docs/design.md §3.3 bilinear), null off the terrain or on nodata. */
  height = async (terrainId: number, x: number, y: number): Promise<number | null> =>
    (await this.request<Schemas["HeightOut"]>("GET", `/api/terrains/${terrainId}/height?x=${x}&y=${y}`)).z;

  rover = (key: string) => this.request<RoverGeometry>("GET", `/api/rovers/${encodeURIComponent(key)}`);

  /** Heights of the finest pyramid level with at most ~4 M cells (for the cursor readout). */
  heights(terrainId: number, shape: [number, number]): Promise<Heights> {
    let level = 0;
    while ((shape[0] >> level) * (shape[1] >> level) > 4_000_000) level++;
    return this.heightsLevel(terrainId, level);
  }

  /** Float32 heights of one pyramid level (0 = full resolution; none = the coarsest), row 0 north, NaN = none. */
  async heightsLevel(terrainId: number, level?: number): Promise<Heights> {
    const query = level === undefined ? "" : `?level=${level}`;
    const response = await fetch(`/api/terrains/${terrainId}/heights${query}`, { credentials: "same-origin" });
    if (!response.ok) throw new ApiError(response.status, "http_error", "cannot load heights");
    const [rows, cols] = response.headers.get("X-Shape")!.split(",").map(Number);
    const cell = response.headers.get("X-Cell-Size")!.split(",").map(Number) as [number, number];
    const origin = response.headers.get("X-Origin")!.split(",").map(Number) as [number, number];
    return { z: new Float32Array(await response.arrayBuffer()), rows, cols, cell, origin };
  }
}
