// Where the overhead view looks, as rules apart from OpenLayers (tested in tests/viewport.test.ts):
// the whole terrain stays fitted until the user pans or zooms, and a seek brings an unseen place
// to the centre but leaves a visible one where it is (the user is looking at it).
type Extent = number[]; // [minX, minY, maxX, maxY]
type XY = [number, number];

/** Fits the terrain into the view on open and on every resize, until the user moves the view. */
export class FitUntilMoved {
  private userMoved = false;
  private fitting = false;

  /** Fit now with ``fit``, unless the user has moved the view; the moves ``fit`` makes are not theirs. */
  fit(fit: () => void): void {
    if (this.userMoved) return;
    this.fitting = true;
    try { fit(); } finally { this.fitting = false; }
  }

  /** The view's centre or resolution changed. */
  moved(): void {
    if (!this.fitting) this.userMoved = true;
  }

  get movedByUser(): boolean {
    return this.userMoved;
  }
}

/** The new centre after a seek to ``at`` while ``extent`` is in sight: null keeps the view. */
export function centreAfterSeek(extent: Extent, at: XY | null): XY | null {
  if (!at) return null;
  const [x0, y0, x1, y1] = extent;
  const inSight = at[0] >= x0 && at[0] <= x1 && at[1] >= y0 && at[1] <= y1;
  return inSight ? null : at;
}
