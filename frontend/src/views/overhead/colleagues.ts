// Colleagues on the overhead view: each one's pointer with their name, and the draft path of a
// route they are dragging, faded once they are idle (state/presence.ts). This user's own pointer
// goes the other way: reported to the presence for the colleagues' views.
import Feature from "ol/Feature";
import LineString from "ol/geom/LineString";
import Point from "ol/geom/Point";
import VectorLayer from "ol/layer/Vector";
import type Map from "ol/Map";
import { unByKey } from "ol/Observable";
import VectorSource from "ol/source/Vector";
import { Circle as CircleStyle, Fill, Stroke, Style, Text } from "ol/style";
import type { PlanContext } from "../../state/context";
import { IDLE_MS, type Colleague } from "../../state/presence";

const COLOURS = ["#ff851b", "#39cccc", "#f012be", "#01ff70", "#7fdbff", "#ffdc00"];

/** A colleague's colour: the same in every view and every browser (from the user name). */
export function colourOf(user: string): string {
  let h = 0;
  for (const c of user) h = (h * 31 + c.charCodeAt(0)) >>> 0;
  return COLOURS[h % COLOURS.length];
}

const withAlpha = (hex: string, alpha: number) =>
  `rgba(${parseInt(hex.slice(1, 3), 16)}, ${parseInt(hex.slice(3, 5), 16)}, ${parseInt(hex.slice(5, 7), 16)}, ${alpha})`;

function styleFor(member: Colleague, now: number): Style[] {
  const idle = now - member.heard > IDLE_MS;
  const colour = withAlpha(colourOf(member.user), idle ? 0.35 : 1);
  const pointer = new Style({
    image: new CircleStyle({ radius: 5, fill: new Fill({ color: colour }), stroke: new Stroke({ color: "#111", width: 1.5 }) }),
    text: new Text({ text: member.user, offsetY: -14, font: "12px sans-serif", fill: new Fill({ color: colour }),
      stroke: new Stroke({ color: "#111", width: 3 }) }),
  });
  const draft = new Style({ stroke: new Stroke({ color: colour, width: 2, lineDash: [8, 6] }) });
  return [pointer, draft];
}

export function mountColleagues(map: Map, ctx: PlanContext): () => void {
  const source = new VectorSource();
  const layer = new VectorLayer({ source, updateWhileAnimating: true, updateWhileInteracting: true });
  map.addLayer(layer);
  const draw = () => {
    const now = Date.now();
    source.clear();
    for (const m of ctx.presence.members) {
      const [pointer, draft] = styleFor(m, now);
      if (m.pointer) {
        const f = new Feature(new Point(m.pointer));
        f.setStyle(pointer);
        source.addFeature(f);
      }
      const path = m.dragging?.waypoints;
      if (path && path.length > 1) {
        const f = new Feature(new LineString(path));
        f.setStyle(draft);
        source.addFeature(f);
      }
    }
  };
  const unsubscribe = ctx.presence.subscribe(draw);
  const fade = window.setInterval(draw, 2000); // idle pointers fade without a message
  const onMove = map.on("pointermove", (e) => {
    const [x, y] = e.coordinate;
    ctx.presence.report({ pointer: [x, y] });
  });
  const target = map.getTargetElement() as HTMLElement;
  const onLeave = () => ctx.presence.report({ pointer: null });
  target.addEventListener("pointerleave", onLeave);
  draw();
  return () => {
    unsubscribe();
    window.clearInterval(fade);
    unByKey(onMove);
    target.removeEventListener("pointerleave", onLeave);
    map.removeLayer(layer);
  };
}
