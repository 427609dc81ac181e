// The undo history: every change is a command with ``run`` and ``undo``, queued so that each is
// based on the revision the previous one left (two quick edits must not both be based on the same
// revision, or the second is refused as stale).
import { markEdit } from "./perf";

export interface Command {
  label: string;
  run(): Promise<void>;
  undo(): Promise<void>;
}

type Listener = () => void;

export class History {
  private done: Command[] = [];
  private undone: Command[] = [];
  private queue: Promise<void> = Promise.resolve();
  private listeners = new Set<Listener>();

  /** ``onChange`` after every completed step; ``onError`` gets each refused one (it is not recorded). */
  constructor(private onChange: () => void = () => {}, private onError: (error: unknown) => void = () => {}) {}

  /** Be told after every completed step (the undo and redo buttons follow canUndo and canRedo). */
  subscribe(listener: Listener): () => void {
    this.listeners.add(listener);
    return () => this.listeners.delete(listener);
  }

  run(command: Command): Promise<void> {
    markEdit();
    return this.enqueue(async () => {
      await command.run();
      this.done.push(command);
      this.undone = [];
      this.changed();
    });
  }

  undo(): Promise<void> {
    markEdit();
    return this.enqueue(async () => {
      const command = this.done.pop();
      if (!command) return;
      await command.undo();
      this.undone.push(command);
      this.changed();
    });
  }

  redo(): Promise<void> {
    markEdit();
    return this.enqueue(async () => {
      const command = this.undone.pop();
      if (!command) return;
      await command.run();
      this.done.push(command);
      this.changed();
    });
  }

  get canUndo(): boolean {
    return this.done.length > 0;
  }

  get canRedo(): boolean {
    return this.undone.length > 0;
  }

  // Commands run one after another: each is based on the revision the previous one left.
  private enqueue(step: () => Promise<void>): Promise<void> {
    const next = this.queue.then(step);
    this.queue = next.catch((error) => this.onError(error));
    return next;
  }

  private changed(): void {
    this.onChange();
    for (const listener of this.listeners) listener();
  }
}
