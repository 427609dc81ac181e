/// <reference types="vitest/config" />
import { defineConfig } from "vite";

// Tests against a live server, run by pytest (tests/test_arrow_columns.py), never by `npm test`.
export default defineConfig({ test: { include: ["tests/live/**/*.live.ts"], environment: "node" } });
