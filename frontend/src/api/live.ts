// The plan's live event stream (the browser's session cookie authenticates it; same origin only),
// and on the same socket the plan's presence: who else is on it, where they point, what they drag.
import type { components } from "./schema";

type Schemas = components["schemas"];
export type PlanEvent = Schemas["PlanEvent"];

/** What the socket says of the plan's presence: everyone on it, one of them changed, one left. */
export type PresenceMessage = Schemas["PresenceAll"] | Schemas["PresenceChanged"] | Schemas["PresenceLeft"];
/** The socket's messages with a ``type`` (events have none): presence, a job of the plan that moved, or
 * the plan's new simulation made on the server (a read of it is now answered from its cache). */
export type TypedMessage = PresenceMessage | Schemas["JobChanged"] | Schemas["SimulationReady"];

export interface PlanStream {
  /** Send this user's presence (pointer, selection, drag); dropped while the socket is reconnecting. */
  send(state: unknown): void;
  close(): void;
}

/**
 * Whether a closed socket is opened again: after a drop, yes; not when the server refused it (4000 +
 * the HTTP status: 4401 the session ended or the account was disabled, 4403, 4404 the plan is gone),
 * since asking again would be refused again.
 */
export function reconnects(code: number): boolean {
  return !(code >= 4400 && code < 4500);
}

/**
 * Subscribe to a plan's changes after event ``after`` (the one that made the state shown: nothing is
 * missed in between) and to its presence; reconnects after a drop, resuming after the last event seen.
 * A refusal (see :func:`reconnects`) ends it: ``onRefused`` gets the close code and the server's reason.
 */
export function subscribePlan(planId: number, after: number | null, onEvent: (e: PlanEvent) => void,
  onPresence: (m: TypedMessage) => void = () => {}, onOpen: () => void = () => {},
  onRefused: (code: number, reason: string) => void = () => {}): PlanStream {
  let socket: WebSocket | null = null;
  let last: number | null = after;
  let closed = false;
  let retry: number | undefined;
  const open = () => {
    const scheme = location.protocol === "https:" ? "wss" : "ws";
    const resume = last === null ? "" : `&after=${last}`;
    socket = new WebSocket(`${scheme}://${location.host}/api/plans/${planId}/events?presence=1${resume}`);
    socket.onopen = onOpen;
    socket.onmessage = (message) => {
      const data = JSON.parse(message.data);
      if (typeof data.type === "string") { onPresence(data as TypedMessage); return; }
      const event = data as PlanEvent;
      last = event.event_id;
      onEvent(event);
    };
    socket.onclose = (event) => {
      if (closed) return;
      if (reconnects(event.code)) retry = window.setTimeout(open, 1000);
      else onRefused(event.code, event.reason);
    };
  };
  open();
  return {
    send: (state) => {
      if (socket?.readyState === WebSocket.OPEN) socket.send(JSON.stringify({ type: "presence", ...(state as object) }));
    },
    close: () => {
      closed = true;
      window.clearTimeout(retry);
      socket?.close();
    },
  };
}
