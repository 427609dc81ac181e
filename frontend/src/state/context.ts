// What every view and panel is given when it mounts, instead of each taking its own list of
// arguments: the server, the store, and for an open plan its undo history and playback clock.
import type { Api } from "../api/client";
import type { Conflicts } from "./conflicts";
import type { PlanJobs } from "./jobs";
import type { Presence } from "./presence";
import type { History } from "./history";
import type { Playback } from "./playback";
import type { Store } from "./store";
import type { WrittenVersions } from "./written";

/** The app outside a plan (login, the plan list): the server and the store. */
export interface AppContext {
  api: Api;
  store: Store;
}

/**
 * An open plan: every edit goes through ``history``, every "where is the rover" follows ``playback``,
 * every edit that ran into a colleague's waits in ``conflicts`` for the user's choice.
 */
export interface PlanContext extends AppContext {
  history: History;
  playback: Playback;
  conflicts: Conflicts;
  written: WrittenVersions;
  presence: Presence;
  jobs: PlanJobs;
}
