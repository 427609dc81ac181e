// The path classes' colours, shared by the overhead view's path and rings, the Path check's legend
// and the 3D ribbon, so that "risky" looks the same wherever it is shown (the seed's colours).

export const CLASS_COLOURS = { safe: "#2ecc40", risky: "#ffdc00", collision: "#ff2a2a" } as const;
export type PathClass = keyof typeof CLASS_COLOURS;

/** ``#rrggbb`` as three numbers in [0, 1] (for vertex colours). */
export function rgb(hex: string): [number, number, number] {
  const n = Number.parseInt(hex.slice(1), 16);
  return [(n >> 16) / 255, ((n >> 8) & 255) / 255, (n & 255) / 255];
}
