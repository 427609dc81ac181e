/// <reference types="vitest/config" />
import { defineConfig } from "vite";

// Built into dist/ and served by the backend itself (no second server in production);
// `npm run dev` proxies the API to a running `wits serve`.
// `npm test` runs the component tests in tests/ (pure modules, no DOM) with Vitest.
export default defineConfig({
  build: { outDir: "dist", emptyOutDir: true, sourcemap: true },
  server: { proxy: { "/api": { target: "http://127.0.0.1:8000", ws: true } } },
  test: { include: ["tests/**/*.test.ts"], environment: "node" },
});
