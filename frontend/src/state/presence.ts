// Who else is on the plan now, where they point, what they select or drag (the server's presence,
// over the plan's event socket: api/live.ts). Never stored, never in the undo history; the
// overhead view draws it, the "On this plan" panel lists it. This user's own state is reported here
// too (the overhead view's pointer and drags, the open hazard window) and sent at most every
// SEND_MS, and again every HEARTBEAT_MS so the server knows this user is still here.
import type { PresenceMessage } from "../api/live";
import type { components } from "../api/schema";

type Schemas = components["schemas"];
/** Someone else on the plan, and when this browser last heard of them (ms, its own clock): idle after IDLE_MS. */
export type Colleague = Schemas["PresenceMember"] & { heard: number };
/** This user's own state, as the socket sends it (PresenceIn without its type). */
export type Own = Omit<Schemas["PresenceIn"], "type">;

export const IDLE_MS = 15_000;
const SEND_MS = 100;
const HEARTBEAT_MS = 30_000;

type Listener = () => void;

export class Presence {
  private others = new Map<string, Colleague>();
  private you: string | null = null;
  private own: Own = { pointer: null, selected: null, dragging: null };
  private send: ((state: Own) => void) | null = null;
  private timer: number | undefined;
  private lastSent = 0;
  private heartbeat: number | undefined;
  private listeners = new Set<Listener>();

  /** Where this user's state goes (the socket); said again at once and then every HEARTBEAT_MS. */
  attach(send: (state: Own) => void): void {
    this.send = send;
    window.clearInterval(this.heartbeat);
    this.heartbeat = window.setInterval(() => this.flush(), HEARTBEAT_MS);
    this.flush();
  }

  /** Everyone else on the plan, the most recently heard first. */
  get members(): Colleague[] {
    return [...this.others.values()].sort((a, b) => b.heard - a.heard);
  }

  /** A message from the server. */
  apply(message: PresenceMessage, now = Date.now()): void {
    if (message.type === "presence_all") {
      this.you = message.you;
      this.others.clear();
      for (const m of message.members) if (m.id !== this.you) this.others.set(m.id, { ...m, heard: now });
    } else if (message.type === "presence") {
      if (message.member.id !== this.you) this.others.set(message.member.id, { ...message.member, heard: now });
    } else {
      this.others.delete(message.id);
    }
    this.changed();
  }

  /** This user's pointer, selection or drag changed. */
  report(change: Partial<Own>): void {
    const next = { ...this.own, ...change };
    if (JSON.stringify(next) === JSON.stringify(this.own)) return;
    this.own = next;
    const wait = this.lastSent + SEND_MS - Date.now();
    if (wait <= 0) this.flush();
    else if (this.timer === undefined) this.timer = window.setTimeout(() => this.flush(), wait);
  }

  subscribe(listener: Listener): () => void {
    this.listeners.add(listener);
    return () => this.listeners.delete(listener);
  }

  dispose(): void {
    window.clearTimeout(this.timer);
    window.clearInterval(this.heartbeat);
    this.listeners.clear();
    this.send = null;
  }

  private flush(): void {
    window.clearTimeout(this.timer);
    this.timer = undefined;
    this.lastSent = Date.now();
    this.send?.(this.own);
  }

  private changed(): void {
    for (const listener of this.listeners) listener();
  }
}
