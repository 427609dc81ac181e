// Loading the store's drives slice (state/drives.ts) for the open plan: the list once, then live from
// the plan's events (state/planWrites.ts applyEvent); the selected drive's columns and comparison when
// the selection changes; the slip model, the prediction and the traverse again when the drives change
// (a new drive refits the model) and the prediction when the plan's revision does. A late answer about
// a drive no longer selected is dropped.
import type { Api } from "../api/client";
import { type DriveSlice, EMPTY_DRIVES, selectionOf } from "./drives";
import type { Store } from "./store";

export class DriveLoader {
  private listKey: string | null = null; // not "": that is the key of an empty list, which loads too
  private listed = false; // the list arrived: before it, nothing is known to load
  private revision = -1;
  private stopped = false;
  private unsubscribe: () => void = () => {};

  constructor(private api: Api, private store: Store) {}

  /** Load the list and follow the store; returns the stop function. */
  start(): () => void {
    const view = this.store.get().view;
    if (!view) return () => {};
    const planId = view.plan.id;
    void this.api.drives(planId).then((list) => {
      const now = this.store.get().view;
      if (this.stopped || now?.plan.id !== planId) return;
      this.listed = true;
      this.store.view({ drives: { ...EMPTY_DRIVES, ...now.drives, list } });
    }).catch(() => {});
    this.unsubscribe = this.store.subscribe(() => this.follow());
    return () => { this.stopped = true; this.unsubscribe(); };
  }

  /** The user picks drive ``id``: it stays shown while it exists. */
  select(id: number): void {
    this.patch({ selected: id, chosen: true, detail: null, comparison: null });
  }

  private slice(): DriveSlice | undefined {
    return this.store.get().view?.drives;
  }

  private patch(p: Partial<DriveSlice>): void {
    const d = this.slice();
    if (d && !this.stopped) this.store.view({ drives: { ...d, ...p } });
  }

  private follow(): void {
    const view = this.store.get().view, d = view?.drives;
    if (!view || !d || this.stopped || !this.listed) return;
    const selected = selectionOf(d.list, d.selected, d.chosen);
    if (selected !== d.selected) { this.patch({ selected, detail: null, comparison: null }); return; }
    if (selected !== null && !d.detail && !this.loading.has(selected) && !this.failed.has(selected)) this.loadDrive(view.plan.id, selected);
    const key = d.list.map((x) => x.id).join(",");
    if (key !== this.listKey) {
      this.listKey = key;
      this.loadModel(view.plan.id, view.terrain.id);
    } else if ((view.simulation?.revision ?? view.revision) !== this.revision) {
      this.revision = view.simulation?.revision ?? view.revision;
      this.loadPrediction(view.plan.id);
    }
  }

  private loading = new Set<number>();
  private failed = new Set<number>(); // not asked again on every change of the store

  private loadDrive(planId: number, id: number): void {
    this.loading.add(id);
    void Promise.all([this.api.drive(planId, id), this.api.driveComparison(planId, id)]).then(([detail, comparison]) => {
      if (this.slice()?.selected === id) this.patch({ detail, comparison });
    }).catch(() => { this.failed.add(id); }).finally(() => this.loading.delete(id));
  }

  private loadModel(planId: number, terrainId: number): void {
    this.revision = this.store.get().view?.simulation?.revision ?? this.store.get().view?.revision ?? -1;
    void this.api.slip(planId).then((slip) => this.patch({ slip })).catch(() => {});
    void this.api.traverse(terrainId).then((traverse) => this.patch({ traverse })).catch(() => {});
    this.loadPrediction(planId);
  }

  private predicting: Promise<void> | null = null;
  private again = false;

  /** One prediction request in flight; a change meanwhile asks once more after it. */
  private loadPrediction(planId: number): void {
    if (this.predicting) { this.again = true; return; }
    this.predicting = this.api.prediction(planId).then((prediction) => this.patch({ prediction })).catch(() => {})
      .finally(() => {
        this.predicting = null;
        if (this.again && !this.stopped) { this.again = false; this.loadPrediction(planId); }
      });
  }
}
