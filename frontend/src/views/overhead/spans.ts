// The coloured path as polylines, one per span of a class (pure: tested alone). A span runs from its
// start to its end along the samples, cut at the exact start and end distances, so that colours
// meet where the simulation says the class changes and not at the nearest sample.
import type { Simulation } from "../../api/client";
import { pointAt } from "../../state/samples";

export interface Span { class: "safe" | "risky" | "collision"; coordinates: [number, number][] }

export function pathSpans(sim: Simulation | null): Span[] {
  const columns = sim?.samples;
  if (!columns || !sim.segments.length) return [];
  const ss = columns.s as number[], xs = columns.x as number[], ys = columns.y as number[];
  const spans: Span[] = [];
  let i = 0;
  for (const span of sim.segments) {
    const start = pointAt(columns, span.start_s), end = pointAt(columns, span.end_s);
    if (!start || !end) continue;
    const coordinates: [number, number][] = [start];
    while (i < ss.length && ss[i] <= span.start_s) i++;
    for (; i < ss.length && ss[i] < span.end_s; i++) coordinates.push([xs[i], ys[i]]);
    coordinates.push(end);
    spans.push({ class: span.class, coordinates });
  }
  return spans;
}

/** The class of each waypoint's turn in place that sweeps into a hazard's margin (safe ones left out). */
export function turnClasses(sim: Simulation | null): Map<number, "risky" | "collision"> {
  const turns = (sim?.turns ?? []).filter((t) => t.class !== "safe");
  return new Map(turns.map((t) => [t.waypoint, t.class as "risky" | "collision"]));
}
