/// <reference types="vitest/config" />
import { defineConfig } from "vite";

// Built into dist/ and served by the backend itself (no second server in production);
// `npm run dev` proxies the API to a running `wits serve`.
// `npm test` runs the component tests in tests/ (pure modules, no DOM) with Vitest.
export default defineConfig({
  // three.js alone is ~600 kB minified; one chunk is fine for an app served from loopback or a LAN.
  build: { outDir: "dist", emptyOutDir: true, sourcemap: true, chunkSizeWarningLimit: 1200 },
  server: { proxy: { "/api": { target: "http://127.0.0.1:8000", ws: true } } },
  test: { include: ["tests/**/*.test.ts"], environment: "node" },
});
