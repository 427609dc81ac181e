// Which lower corner of the 3D view the close-up inset sits in (pure, Vitest): the left one, unless
// the rover is drawn under it (or under its fold button), then the right one, and back only when the
// rover comes under that one. It never covers the rover it shows. In a 3D view lower than LOW px it
// starts folded: open, it would cover half of that view's height and the path with it.

export type Side = "left" | "right";
export interface Rect { left: number; top: number; right: number; bottom: number }

const CLEAR = 12; // pixels kept between the rover and the inset's edge

/** The side for the inset now at ``side`` with box ``box`` in a view ``left``..``right`` wide, the rover at ``rover``. */
export function insetSide(side: Side, box: Rect, view: { left: number; right: number }, rover: { x: number; y: number } | null): Side {
  if (!rover || !covers(box, rover)) return side;
  // The same box in the other corner (the inset keeps its size): move only when that one is clear.
  const other: Rect = { ...box, left: view.left + view.right - box.right, right: view.left + view.right - box.left };
  return covers(other, rover) ? side : side === "left" ? "right" : "left";
}

function covers(b: Rect, p: { x: number; y: number }): boolean {
  return p.x >= b.left - CLEAR && p.x <= b.right + CLEAR && p.y >= b.top - CLEAR && p.y <= b.bottom + CLEAR;
}

const LOW = 360;

/** Whether the inset starts folded in a 3D view ``height`` px high (the user's fold and unfold stick). */
export function startsFolded(height: number): boolean {
  return height < LOW;
}
