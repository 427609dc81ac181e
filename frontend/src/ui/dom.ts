// The DOM helpers every view and panel builds with. They live here, not in a panel, so that views
// and panels depend on ui/ and never on each other (and ui/ on no state/: it only draws).
import { ENDED } from "../api/client";

/** What every mount returns: the view or panel takes itself and its subscriptions down. */
export interface Panel {
  dispose(): void;
}

export function el<K extends keyof HTMLElementTagNameMap>(
  tag: K,
  attrs: Record<string, string> = {},
  ...children: (Node | string)[]
): HTMLElementTagNameMap[K] {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  node.append(...children);
  return node;
}

/** A labelled form field whose error message sits next to it. */
export function field(label: string, input: HTMLInputElement | HTMLSelectElement): { row: HTMLElement; error: HTMLElement } {
  const id = `f-${Math.random().toString(36).slice(2, 9)}`;
  input.id = id;
  const error = el("span", { class: "field-error", role: "alert", id: `${id}-error` });
  input.setAttribute("aria-describedby", error.id);
  const row = el("div", { class: "field" }, el("label", { for: id }, label), input, error);
  return { row, error };
}

/** The numbers typed into ``inputs``, or null after explaining each one that is not a number. */
export function readNumbers<K extends string>(inputs: Record<K, HTMLInputElement>,
  errors: Record<K, { error: HTMLElement }>, keys: readonly K[]): Record<K, number> | null {
  const out = {} as Record<K, number>;
  let ok = true;
  for (const key of keys) {
    const text = inputs[key].value.trim();
    out[key] = Number(text);
    if (text === "" || !Number.isFinite(out[key])) {
      errors[key].error.textContent = "a number is needed";
      ok = false;
    }
  }
  return ok ? out : null;
}

/** The rows of a refused file (line, field, message), as list items. */
export function badRows(rows: { line: number; message: string; field?: string }[]): HTMLElement[] {
  return rows.map((r) => el("li", {}, `line ${r.line}${r.field ? ` (${r.field})` : ""}: ${r.message}`));
}

/**
 * A job's progress bar with its Cancel button (hidden while no job runs). ``show(job)`` updates it;
 * ``null`` hides it. The bar is labelled, so screen readers and tests find it by name.
 */
export function jobProgress(label: string, onCancel: (id: number) => void):
  { row: HTMLElement; show(job: { id: number; state: string; progress: number } | null): void } {
  const bar = el("progress", { max: "1", value: "0", "aria-label": label });
  const cancel = el("button", { type: "button", class: "secondary" }, "Cancel");
  const row = el("div", { class: "job", hidden: "" }, bar, cancel);
  let id: number | null = null;
  cancel.addEventListener("click", () => { if (id !== null) onCancel(id); });
  return {
    row,
    show(job) {
      row.hidden = !job || ENDED.includes(job.state);
      id = job?.id ?? null;
      if (job) bar.value = job.progress;
      cancel.disabled = !job || job.state === "cancelled";
    },
  };
}
