// The plan's live event stream (the browser's session cookie authenticates it; same origin only).
import type { components } from "./schema";

export type PlanEvent = components["schemas"]["PlanEvent"];

/** Subscribe to a plan's changes; reconnects after a drop, resuming after the last event seen. */
export function subscribePlan(planId: number, onEvent: (e: PlanEvent) => void): () => void {
  let socket: WebSocket | null = null;
  let last: number | null = null;
  let closed = false;
  let retry: number | undefined;
  const open = () => {
    const scheme = location.protocol === "https:" ? "wss" : "ws";
    const after = last === null ? "" : `?after=${last}`;
    socket = new WebSocket(`${scheme}://${location.host}/api/plans/${planId}/events${after}`);
    socket.onmessage = (message) => {
      const event = JSON.parse(message.data) as PlanEvent;
      last = event.event_id;
      onEvent(event);
    };
    socket.onclose = () => { if (!closed) retry = window.setTimeout(open, 1000); };
  };
  open();
  return () => {
    closed = true;
    window.clearTimeout(retry);
    socket?.close();
  };
}
