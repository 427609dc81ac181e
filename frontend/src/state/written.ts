// What this user's own commands last wrote on the open plan (PlanContext.written): the version each
// step is based on.
//
// A step is based on the newest version this user has seen of what it changes: what the user was
// looking at when they made the edit, or what their own previous write of the same object answered,
// whichever is newer. (Two quick drags of one hazard: the second began before the first was saved,
// yet it must not conflict with the first.) An undo is based on what this user wrote last, so a
// colleague's change since is a conflict for the user to resolve, never silently reverted.
//
// A hazard deleted and added again by undo comes back with a new id; commands name a hazard by the
// id it had when they were made, and ``hazard(key)`` says which id and version it has now.
interface Written {
  id: number;
  version: number;
}

export class WrittenVersions {
  private keyOf = new Map<number, number>();
  private hazards = new Map<number, Written>();
  waypoints = 0;
  settings = 0;

  /** The stable name of hazard ``id`` (the id it first had in this session). */
  key(id: number): number {
    return this.keyOf.get(id) ?? id;
  }

  /** Hazard ``key`` as this user last wrote it (undefined: never). */
  hazard(key: number): Written | undefined {
    return this.hazards.get(key);
  }

  wroteHazard(key: number, hazard: Written): void {
    this.keyOf.set(hazard.id, key);
    this.hazards.set(key, { id: hazard.id, version: hazard.version });
  }
}
