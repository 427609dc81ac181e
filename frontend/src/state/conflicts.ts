// A true edit conflict (the server's 409 edit_conflict: the very object this user changed was changed by
// someone else since) waits here for the user's choice; panels/conflictDialog.ts shows it. Nothing the
// user typed or dragged is dropped without that choice.
import type { ErrorDetail } from "../api/client";

/** Keep mine (write it over theirs), keep theirs (write nothing), or edit mine again on top of theirs. */
export type Choice = "mine" | "theirs" | "edit";

export interface Conflict {
  /** What changed: "hazard", "waypoints", "settings" or "plan" (its name and rover). */
  what: string;
  /** The user's edit, as it would be written. */
  mine: unknown;
  /** The object as the colleague left it (null: they deleted it). */
  theirs: unknown;
  changedBy: string | null;
  changedAt: string | null;
  /** Why: the command that ran into it (e.g. "edit hazard", "undo waypoints"). */
  label: string;
}

type Listener = (pending: Conflict | null) => void;

export class Conflicts {
  private queue: { conflict: Conflict; resolve: (c: Choice) => void }[] = [];
  private listeners = new Set<Listener>();

  /** The user's choice for ``conflict`` (conflicts are asked one at a time, in order). */
  choose(conflict: Conflict): Promise<Choice> {
    return new Promise((resolve) => {
      this.queue.push({ conflict, resolve });
      if (this.queue.length === 1) this.changed();
    });
  }

  /** The conflict shown now, if any. */
  get pending(): Conflict | null {
    return this.queue[0]?.conflict ?? null;
  }

  /** The user chose for the conflict shown; the next one, if any, is shown. */
  answer(choice: Choice): void {
    const head = this.queue.shift();
    head?.resolve(choice);
    this.changed();
  }

  subscribe(listener: Listener): () => void {
    this.listeners.add(listener);
    return () => this.listeners.delete(listener);
  }

  /** Drop every pending question (the plan is closed): each counts as keeping theirs. */
  dispose(): void {
    for (const { resolve } of this.queue.splice(0)) resolve("theirs");
    this.listeners.clear();
  }

  private changed(): void {
    for (const listener of this.listeners) listener(this.pending);
  }
}

/** The conflict a refused write's error describes. */
export function conflictOf(detail: Partial<ErrorDetail>, mine: unknown, label: string): Conflict {
  return { what: detail.object ?? "plan", mine, theirs: detail.current ?? null, changedBy: detail.changed_by ?? null,
    changedAt: detail.changed_at ?? null, label };
}

/** Thrown by a command whose user kept the colleague's version: nothing to record, nothing went wrong. */
export class KeptTheirs extends Error {
  constructor() {
    super("kept the colleague's version");
  }
}

/** Thrown by a command whose user chose to edit their change again, starting from the colleague's version. */
export class EditAgain extends KeptTheirs {
  constructor(readonly mine: unknown, readonly theirs: unknown) {
    super();
  }
}
