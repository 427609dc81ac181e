// The 3D view: the terrain (chunked level of detail from the terrain's height and image tiles, or
// before they exist two meshes from the pyramid with the overhead image), the coloured path, the
// hazards and the articulated rover posed at the playback position. Orbit camera, or a follow
// camera that keeps the rover in the middle. Renders only when something moved.
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import type { Heights, RoverGeometry } from "../../api/client";
import { tileMatrixSet, tilesOf } from "../../api/heightTiles";
import type { PlanContext } from "../../state/context";
import { heightAt } from "../../state/heights";
import { poseAt } from "../../state/samples";
import type { PlanView } from "../../state/store";
import { el, Panel } from "../../ui/dom";
import { ChunkedTerrain, gridOf, terrainCamera } from "./chunks";
import { disposeTree, hazardGroup, pathRibbon } from "./overlays";
import { RoverModel } from "./rover";
import { Bounds, TerrainLod, thin } from "./terrain";

const COARSE_SIDE = 96; // cells on the larger side of the whole-terrain mesh
const PATCH_CELLS = 96; // cells on a side of the detailed patch near the camera

export function mountScene3d(root: HTMLElement, { api, store, playback }: PlanContext): Panel {
  const follow = el("button", { type: "button", "aria-pressed": "false", class: "secondary" }, "Follow camera");
  const wrap = el("div", { class: "scene3d", "data-testid": "scene-3d", "data-ready": "false", "data-frames": "0" },
    follow);
  root.append(wrap);
  let renderer: THREE.WebGLRenderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
  } catch {
    wrap.append(el("p", { class: "problem" }, "This browser cannot show the 3D view (no WebGL)."));
    return { dispose: () => wrap.remove() };
  }
  renderer.setPixelRatio(1); // software rendering: pixels are the cost
  renderer.outputColorSpace = THREE.LinearSRGBColorSpace;
  renderer.domElement.setAttribute("aria-label", "3D view of the terrain, path and rover");
  renderer.domElement.setAttribute("role", "img");
  wrap.prepend(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x1a1310);
  scene.add(new THREE.HemisphereLight(0xfff2e6, 0x3a2a20, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.8);
  sun.position.set(-1, 1, 2);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(50, 1, 0.05, 1e5);
  camera.up.set(0, 0, 1); // the world is z-up (DESIGN §3)
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.enableDamping = false;

  let view: PlanView = store.get().view!;
  const [x0, y0, x1, y1] = view.terrain.info.bounds as Bounds;
  const zr = (view.terrain.info as { z_range?: [number, number] }).z_range;
  // Shift the world so GPU float32 keeps centimetres on projected coordinates of 10⁶ m.
  const origin = new THREE.Vector3((x0 + x1) / 2, (y0 + y1) / 2, zr ? zr[0] : 0);
  const size = Math.max(x1 - x0, y1 - y0);
  camera.position.set(0, -size * 0.75, size * 0.55);
  controls.target.set(0, 0, 0);
  controls.update();

  let coarse: Heights | null = null;
  let rover: RoverModel | null = null;
  let path: THREE.Mesh | null = null;
  let hazards: THREE.Group | null = null;
  let shown: { sim: unknown; hazards: unknown } = { sim: undefined, hazards: undefined };
  let following = false;
  let frames = 0, queued = false, alive = true;
  let lod: TerrainLod | null = null;
  let chunked: ChunkedTerrain | null = null;
  const tiles = tilesOf(view.terrain);
  const texture = tiles ? null : new THREE.TextureLoader().load(api.imageUrl(view.terrain.id), () => requestRender());
  if (texture) {
    texture.colorSpace = THREE.NoColorSpace;
    texture.anisotropy = 1;
    texture.generateMipmaps = false; texture.minFilter = THREE.LinearFilter;
  }
  // Unlit: the overhead image (an ortho, or the hillshade synthesized from the DEM) carries its
  // own shading, and a software renderer saves the lighting work per vertex and pixel.
  const ground = new THREE.MeshBasicMaterial({ map: texture });
  const cannot = () => wrap.append(el("p", { class: "problem" }, "The terrain heights cannot be loaded."));

  // The terrain's tiles, once prepared: a quadtree of chunks from its TileMatrixSet.
  if (tiles) {
    void tileMatrixSet(tiles).then((tms) => {
      if (!alive) return;
      chunked = new ChunkedTerrain(tiles, gridOf(tiles, tms, [x0, y0, x1, y1], zr ?? [0, 0]), origin, requestRender);
      scene.add(chunked.group);
      requestRender();
    }, cannot);
  }
  // The pyramid's coarsest level (at most 256 cells a side), thinned to COARSE_SIDE, for the
  // whole terrain; the plan's finest loaded heights for the patch near the camera. With tiles
  // only the ground under what is draped: the chunks draw the terrain.
  void api.heightsLevel(view.terrain.id).then((c) => {
    if (!alive) return;
    coarse = thin(c, COARSE_SIDE);
    if (!tiles) {
      lod = new TerrainLod(coarse, [x0, y0, x1, y1], origin, ground, PATCH_CELLS);
      if (view.heights) lod.setFine(view.heights);
      scene.add(lod.group);
    }
    followCamera();
    sync(true);
  }, cannot);

  /** The ground the path and hazards are draped on. */
  function groundAt(x: number, y: number): number | null {
    const a = coarse ? heightAt(coarse, x, y) : null, b = chunked?.heightAt(x, y) ?? heightAt(view.heights, x, y);
    // Chunks: the finest surface, which is what is drawn near the path. Two meshes: the higher of
    // the two surfaces, so what is draped stays on top of both.
    if (tiles) return b ?? a;
    return a === null ? b : b === null ? a : Math.max(a, b);
  }

  /** Let the terrain's detail follow the camera (and the rover, for the chunks). */
  function followCamera(): void {
    if (chunked) {
      updateChunks(chunked);
      redrape(chunked);
      return;
    }
    if (!lod) return;
    const t = controls.target;
    if (lod.update(t.x + origin.x, t.y + origin.y, camera.position.distanceTo(t))) wrap.dataset.triangles = String(lod.triangles);
  }

  // Re-drape the path and hazards as full-resolution height tiles arrive, at most once a second
  // (the draping walks every sample; the tiles come in bursts).
  let drapedOn = 0, drapedAt = 0, drapeLater = 0;
  function redrape(c: ChunkedTerrain): void {
    if (c.finestHeights === drapedOn || !coarse) return;
    const wait = drapedAt + 1000 - performance.now();
    if (wait > 0) {
      if (!drapeLater) drapeLater = window.setTimeout(() => { drapeLater = 0; requestRender(); }, wait);
      return;
    }
    drapedOn = c.finestHeights; drapedAt = performance.now();
    sync(true);
  }

  function updateChunks(c: ChunkedTerrain): void {
    const r = rover?.root.visible ? rover.root.position : null;
    const focus = r && rover ? [{ x: r.x + origin.x, y: r.y + origin.y, r: rover.span / 2 + 0.5 }] : [];
    c.update(terrainCamera(camera, origin, renderer.domElement.height), focus);
    const under = r ? c.drawnAt(r.x + origin.x, r.y + origin.y) : null;
    const st = c.stats;
    wrap.dataset.chunks = String(st.chunks);
    wrap.dataset.terrainMeshes = String(st.meshes);
    wrap.dataset.finestZoomUnderRover = under ? String(Math.min(under.z, c.grid.heightZoom)) : "";
    wrap.dataset.chunkZoomUnderRover = under ? String(under.z) : "";
  }

  let shownRover: RoverGeometry | null = null;
  const loadRover = (g: RoverGeometry | null) => {
    if (g === shownRover || !g) return;
    shownRover = g;
    if (rover) { scene.remove(rover.root); rover.dispose(); }
    rover = new RoverModel(g);
    scene.add(rover.root);
    placeRover();
  };

  // Only what changed is rebuilt and drawn: a software renderer pays for every frame.
  function sync(force = false): void {
    if (!coarse) return;
    const changed = force || shown.sim !== view.simulation || shown.hazards !== view.hazards;
    if (!changed) return;
    if (force || shown.sim !== view.simulation) {
      if (path) { scene.remove(path); disposeTree(path); path = null; }
      if (view.simulation) {
        path = pathRibbon(view.simulation, groundAt, origin, Math.max(0.25, size / 600));
        if (path) scene.add(path);
      }
    }
    if (force || shown.hazards !== view.hazards) {
      if (hazards) { scene.remove(hazards); disposeTree(hazards); }
      hazards = hazardGroup(view.hazards, groundAt, origin);
      scene.add(hazards);
    }
    shown = { sim: view.simulation, hazards: view.hazards };
    placeRover();
  }

  function placeRover(): void {
    const columns = view.simulation?.samples;
    if (!rover) return;
    const pose = columns ? poseAt(columns, playback.get().s) : null;
    const before = rover.root.position.clone();
    rover.setPose(pose, origin);
    if (following && pose) {
      // Carry the camera along with the rover, so the user can still orbit around it.
      camera.position.add(rover.root.position.clone().sub(before));
      controls.target.copy(rover.root.position);
      controls.update();
    }
    requestRender();
  }

  follow.addEventListener("click", () => {
    following = !following;
    follow.setAttribute("aria-pressed", String(following));
    if (following && rover?.root.visible) {
      const p = rover.root.position;
      const heading = rover.root.rotation.z;
      const back = rover.span * 2.2;
      camera.position.set(p.x - Math.cos(heading) * back, p.y - Math.sin(heading) * back, p.z + back * 0.6);
      controls.target.copy(p);
      controls.update();
    }
    requestRender();
  });

  function requestRender(): void {
    if (queued || !alive) return;
    queued = true;
    requestAnimationFrame(() => {
      queued = false;
      if (!alive) return;
      followCamera();
      renderer.render(scene, camera);
      frames++;
      wrap.dataset.frames = String(frames);
      if (chunked) {
        wrap.dataset.triangles = String(renderer.info.render.triangles); // drawn in this frame
        wrap.dataset.complete = String(chunked.complete); // every chunk wanted is drawn
      }
      const drawn = chunked ? chunked.complete : texture?.image;
      if (coarse && drawn && (!view.simulation?.samples || rover?.root.visible) && wrap.dataset.ready !== "true") {
        wrap.dataset.ready = "true";
        performance.mark("wits:scene-first-frame");
      }
    });
  }

  function resize(): void {
    const r = wrap.getBoundingClientRect();
    const w = Math.max(160, Math.floor(r.width)), h = Math.max(160, Math.floor(r.height));
    renderer.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    requestRender();
  }

  controls.addEventListener("change", requestRender);
  renderer.domElement.tabIndex = 0;
  controls.listenToKeyEvents(renderer.domElement); // arrow keys pan, as in the overhead view

  // Hazards: the comment on hover, the hazard window on a click (not at the end of an orbit).
  const raycaster = new THREE.Raycaster();
  const hazardUnder = (e: PointerEvent) => {
    if (!hazards) return null;
    const r = renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
    raycaster.setFromCamera(ndc, camera);
    const hit = raycaster.intersectObjects(hazards.children, false).find((h) => h.object.userData.hazardId !== undefined);
    return hit ? view.hazards.find((h) => h.id === hit.object.userData.hazardId) ?? null : null;
  };
  let pressedAt: [number, number] | null = null;
  renderer.domElement.addEventListener("pointermove", (e) => {
    if (e.buttons) return;
    const h = hazardUnder(e);
    renderer.domElement.title = h ? h.comment || "hazard" : "";
  });
  renderer.domElement.addEventListener("pointerdown", (e) => { pressedAt = [e.clientX, e.clientY]; });
  renderer.domElement.addEventListener("pointerup", (e) => {
    const still = pressedAt && Math.abs(e.clientX - pressedAt[0]) + Math.abs(e.clientY - pressedAt[1]) < 4;
    pressedAt = null;
    const h = still ? hazardUnder(e) : null;
    if (h) store.view({ editing: { hazard: h, x: h.x, y: h.y } });
  });
  const observer = new ResizeObserver(resize);
  observer.observe(wrap);
  const unsubscribeStore = store.subscribe((state) => {
    if (!state.view) return;
    const heightsArrived = state.view.heights !== null && state.view.heights !== view.heights;
    view = state.view;
    loadRover(view.rover);
    if (heightsArrived) { lod?.setFine(view.heights!); followCamera(); }
    sync(heightsArrived); // re-drape the path and hazards on the finer surface
  });
  const unsubscribeClock = playback.subscribe(() => placeRover());
  loadRover(view.rover);
  resize();
  return {
    dispose: () => {
      alive = false;
      clearTimeout(drapeLater);
      unsubscribeStore();
      unsubscribeClock();
      observer.disconnect();
      controls.dispose();
      disposeTree(scene);
      texture?.dispose();
      lod?.dispose();
      chunked?.dispose();
      rover?.dispose();
      renderer.dispose();
      wrap.remove();
    },
  };
}
