// An edit that ran into a colleague's change of the same object (state/conflicts.ts): the two versions
// side by side, mine and theirs with who changed it and when, and the choice. Nothing is dropped
// until the user picks one.
import type { Choice, Conflict } from "../state/conflicts";
import type { PlanContext } from "../state/context";
import { el, Panel } from "../ui/dom";
import { describe, titleOf } from "../state/conflictText";

export function mountConflictDialog(root: HTMLElement, ctx: PlanContext): Panel {
  const title = el("h2", { id: "conflict-title" });
  const mine = el("ul", { "aria-label": "Your version" });
  const theirs = el("ul", { "aria-label": "Their version" });
  const theirsHead = el("h3", {});
  const keepMine = el("button", { type: "button" }, "Keep mine");
  const keepTheirs = el("button", { type: "button", class: "secondary" }, "Keep theirs");
  const editMine = el("button", { type: "button", class: "secondary" }, "Edit mine");
  const dialog = el("dialog", { "aria-labelledby": "conflict-title", class: "conflict" },
    title, el("div", { class: "versions" },
      el("section", {}, el("h3", {}, "Yours"), mine), el("section", {}, theirsHead, theirs)),
    el("div", { class: "buttons" }, keepMine, editMine, keepTheirs));
  root.append(dialog);

  const show = (c: Conflict | null) => {
    if (!c) { if (dialog.open) dialog.close(); return; }
    const when = c.changedAt ? new Date(c.changedAt).toLocaleTimeString() : "";
    title.textContent = titleOf(c);
    theirsHead.textContent = `${c.changedBy ?? "Theirs"}${when ? `, ${when}` : ""}`;
    const mineShown = c.what === "settings" || c.what === "plan" ? { ...(c.theirs as object), ...(c.mine as object) } : c.mine;
    mine.replaceChildren(...describe(c.what, mineShown).map((line) => el("li", {}, line)));
    theirs.replaceChildren(...describe(c.what, c.theirs).map((line) => el("li", {}, line)));
    keepMine.textContent = c.theirs === null ? "Add mine again" : "Keep mine";
    editMine.hidden = c.what !== "hazard" || c.theirs === null || c.mine === null; // the Hazard window, on theirs
    if (!dialog.open) dialog.showModal();
    keepMine.focus();
  };
  const answer = (choice: Choice) => ctx.conflicts.answer(choice);
  keepMine.addEventListener("click", () => answer("mine"));
  keepTheirs.addEventListener("click", () => answer("theirs"));
  editMine.addEventListener("click", () => answer("edit"));
  // Escape closes a modal dialog: that keeps theirs (the plan as it is), the choice that changes nothing.
  dialog.addEventListener("cancel", (event) => { event.preventDefault(); answer("theirs"); });
  const unsubscribe = ctx.conflicts.subscribe(show);
  show(ctx.conflicts.pending);
  return { dispose: () => { unsubscribe(); dialog.remove(); } };
}
