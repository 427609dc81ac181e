// User-timing marks for the figures `make bench` reads: edit → path recoloured, plan open → first
// frame. Names begin with "wits:" so they are easy to find among the browser's own entries.
let editStartedAt: number | null = null;

/** An edit happened (a click, a drag step, a typed value): the next recolouring answers it. */
export function markEdit(): void {
  editStartedAt = performance.now();
  performance.mark("wits:edit");
}

/** A simulation was drawn on the path: close the measure of the edit that asked for it, if any. */
export function markRecoloured(): void {
  if (editStartedAt === null) return;
  performance.measure("wits:edit-recoloured", { start: editStartedAt, end: performance.now() });
  editStartedAt = null;
}
