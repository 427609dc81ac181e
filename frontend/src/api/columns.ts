// The simulation's sample columns as an Apache Arrow IPC stream (docs/design.md §8.4): asked for with
// `Accept: application/vnd.apache.arrow.stream`, decoded here into exactly the JSON answer's shape
// (plain arrays, null where the JSON has null), so the rest of the app never knows which form came.
// Reading typed buffers is a fraction of parsing 10^6 numbers of JSON text.
import { type Data, tableFromIPC } from "apache-arrow";

export const ARROW = "application/vnd.apache.arrow.stream";

/** The values of a float or integer column's chunk, null where its validity bit is clear. */
function numbers(data: Data, out: (number | null)[]): void {
  const values = data.values as ArrayLike<number>, bits = data.nullBitmap, offset = data.offset;
  for (let i = 0; i < data.length; i++) {
    const k = offset + i;
    out.push(data.nullCount > 0 && bits && !(bits[k >> 3] & (1 << (k & 7))) ? null : values[k]);
  }
}

/** A dictionary-encoded string column's chunk (hazard_class), as its strings. */
function strings(data: Data, out: (string | null)[]): void {
  const words = data.dictionary!, indices = data.values as ArrayLike<number>;
  const names = Array.from({ length: words.length }, (_, i) => words.get(i) as string);
  for (let i = 0; i < data.length; i++) out.push(names[indices[data.offset + i]]);
}

/** A fixed-size-list column's chunk (wheel_z: 6 per sample), as one array per sample. */
function lists(data: Data, out: (number | null)[][]): void {
  const size = (data.type as unknown as { listSize: number }).listSize, flat: (number | null)[] = [];
  numbers(data.children[0], flat);
  for (let i = 0; i < data.length; i++) out.push(flat.slice((data.offset + i) * size, (data.offset + i + 1) * size));
}

function column(chunks: readonly Data[]): unknown[] {
  const out: unknown[] = [];
  for (const data of chunks) {
    if (data.dictionary) strings(data, out as (string | null)[]);
    else if (data.children.length) lists(data, out as (number | null)[][]);
    else numbers(data, out as (number | null)[]);
  }
  return out;
}

/** The JSON document of an Arrow stream made by the server (wits.plans.columnar): samples back in place. */
export function fromArrow<T>(bytes: ArrayBuffer | Uint8Array): T {
  const table = tableFromIPC(bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes));
  const meta = table.schema.metadata;
  const text = meta.get("wits:document");
  if (text === undefined) throw new Error("not a wits Arrow stream: no wits:document in its metadata");
  const document = JSON.parse(text) as Record<string, unknown>;
  const path = (meta.get("wits:samples") ?? "").split(".").filter(Boolean);
  if (!path.length) return document as T;
  const samples: Record<string, unknown[]> = {};
  for (const field of table.schema.fields) samples[field.name] = column(table.getChild(field.name)!.data);
  let at = document;
  for (const key of path.slice(0, -1)) at = at[key] as Record<string, unknown>;
  at[path[path.length - 1]] = samples;
  return document as T;
}
