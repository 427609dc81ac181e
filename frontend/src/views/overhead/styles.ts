// How the overhead view's vector layers look: the colours and sizes the seed's canvas drawing used,
// so screenshots, pixel tests and people's habits carry over to the OpenLayers view.
import type { FeatureLike } from "ol/Feature";
import { Fill, RegularShape, Stroke, Style, Text } from "ol/style";
import CircleStyle from "ol/style/Circle";
import type { State } from "ol/render";
import { CLASS_COLOURS, type PathClass } from "../../ui/colours";

const HAZARD = "#ffdc00";
const GHOST = "#7fdbff";

const hazardFill = new Fill({ color: "rgba(255, 220, 0, 0.25)" });
const hazardStroke = new Stroke({ color: HAZARD, width: 2 });
// A hazard smaller than two screen pixels still shows as a dot at its centre.
const hazardDot = new Style({ image: new CircleStyle({ radius: 2, fill: hazardFill, stroke: hazardStroke }) });
const hazardArea = new Style({ fill: hazardFill, stroke: hazardStroke });

export function hazardStyle(feature: FeatureLike, resolution: number): Style[] {
  const radius = (feature.get("radius") as number | undefined) ?? 0;
  return radius / resolution < 2 ? [hazardArea, hazardDot] : [hazardArea];
}

// Suggestions are dashed until a person accepts them; the clear fill still counts for a click
// (OpenLayers' hit detection draws fills whatever their colour).
export const suggestionStyle = new Style({
  fill: new Fill({ color: "rgba(0, 0, 0, 0)" }),
  stroke: new Stroke({ color: HAZARD, width: 2, lineDash: [6, 4] }),
});

const spanStyles = Object.fromEntries(Object.entries(CLASS_COLOURS).map(([k, color]) =>
  [k, new Style({ stroke: new Stroke({ color, width: 4, lineCap: "round" }) })])) as Record<PathClass, Style>;
const plainPath = new Style({ stroke: new Stroke({ color: "#cccccc", width: 4, lineCap: "round" }) });

/** A span of the path in its class's colour; the waypoint polyline in grey before it is simulated. */
export const pathStyle = (feature: FeatureLike): Style => spanStyles[feature.get("class") as PathClass] ?? plainPath;

export const ghostStyle = new Style({ stroke: new Stroke({ color: GHOST, width: 3, lineDash: [10, 6] }) });
export const blockedStyle = new Style({
  image: new RegularShape({ points: 4, radius: 14, radius2: 0, angle: Math.PI / 4, stroke: new Stroke({ color: "#ff2a2a", width: 3 }) }),
});

const waypointDot = new CircleStyle({ radius: 6, fill: new Fill({ color: "#ffffff" }) });
const ringStyles = Object.fromEntries(Object.entries(CLASS_COLOURS).map(([k, color]) =>
  [k, new Style({ image: new CircleStyle({ radius: 10, stroke: new Stroke({ color, width: 3 }) }) })])) as Record<PathClass, Style>;

/** A waypoint: a white dot with its number, and a ring when its turn in place is risky or collides. */
export function waypointStyle(feature: FeatureLike): Style[] {
  const turn = feature.get("turn") as PathClass | undefined;
  const dot = new Style({
    image: waypointDot,
    text: new Text({ text: String((feature.get("index") as number) + 1), font: "10px sans-serif", fill: new Fill({ color: "#000" }) }),
  });
  return turn && turn !== "safe" ? [ringStyles[turn], dot] : [dot];
}

/** Where a click would insert a waypoint on the path (the Modify interaction's vertex). */
export const insertHintStyle = new Style({ image: new CircleStyle({ radius: 5, stroke: new Stroke({ color: "#ffffff", width: 2 }) }) });

/** The rover at the playback position: a ring with a tick for its heading (clockwise from north). */
export const markerStyle = new Style({
  renderer(coordinates, state: State) {
    const [x, y] = coordinates as number[];
    const k = state.pixelRatio;
    const heading = ((state.feature.get("heading") as number | undefined) ?? 0) * Math.PI / 180;
    const ctx = state.context;
    ctx.beginPath();
    ctx.arc(x, y, 9 * k, 0, 2 * Math.PI);
    ctx.moveTo(x + 9 * k * Math.sin(heading), y - 9 * k * Math.cos(heading));
    ctx.lineTo(x + 18 * k * Math.sin(heading), y - 18 * k * Math.cos(heading));
    ctx.lineWidth = 3 * k;
    ctx.strokeStyle = "#ffffff";
    ctx.stroke();
  },
});
