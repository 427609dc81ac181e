"""The benchmarks' orbit of the 3D view, driven from inside the page (bench_web, bench_mission_web).

A continuous left-button drag across the 3D canvas, one pointer move per display frame: Playwright's
own mouse moves wait for a round trip each and arrive at ~30 a second on this machine, which would
measure the test driver, not the app's rendering. Frames are the changes of the view's `data-frames`,
timed in the page.
"""

ORBIT_JS = """(seconds) => new Promise((done) => {
      const scene = document.querySelector("[data-testid=scene-3d]");
      const canvas = scene.querySelector("canvas");
      const box = canvas.getBoundingClientRect();
      const cx = box.left + box.width / 2, cy = box.top + Math.min(box.height, innerHeight - box.top) / 2;
      const at = [], triangles = [];
      new MutationObserver(() => { at.push(performance.now()); triangles.push(Number(scene.dataset.triangles)); })
        .observe(scene, { attributeFilter: ["data-frames"] });
      const fire = (type, x) => canvas.dispatchEvent(new PointerEvent(type, { bubbles: true, pointerId: 1,
        pointerType: "mouse", isPrimary: true, button: 0, buttons: type === "pointerup" ? 0 : 1, clientX: x, clientY: cy }));
      fire("pointerdown", cx);
      const t0 = performance.now();
      let i = 0;
      const step = () => {
        if (performance.now() - t0 > seconds * 1000) {
          fire("pointerup", cx);
          const gaps = at.slice(1).map((t, k) => t - at[k]).sort((a, b) => a - b);
          done([(at.length - 1) / (at[at.length - 1] - at[0]) * 1000, gaps[gaps.length >> 1],
            `${Math.round(box.width)}x${Math.round(box.height)}`, Math.max(0, ...triangles.filter(Number.isFinite))]);
          return;
        }
        i++;
        fire("pointermove", cx + 80 * Math.sin(i / 15));
        requestAnimationFrame(step);
      };
      requestAnimationFrame(step);
    })"""


def orbit_in_page(page, seconds: float) -> list:
    """[frames per second, median ms between frames, "WxH" of the canvas, most triangles drawn]."""
    return page.evaluate(ORBIT_JS, seconds)
