// ?test: the hooks the browser tests drive the page with (window.cpgTest). Time only
// moves through step(); the seed is fixed (?seed=N, default 1); every call made on the
// player is logged so a test can replay it through the Python binding.
import { Vector3 } from "three";

/** Plain numbers (JSON-safe) of a typed array. */
const plain = (array) => Array.from(array);

/** @param {Viewer} viewer  @param {Promise} ready  settles when the first file plays */
export function installTestHooks(viewer, ready) {
  const hooks = {
    /** Resolves once the first clip or model plays (to the state). */
    ready: ready.then(() => hooks.state()),

    /** Advances `n` frames of `dt` s (default 1/60), poses and draws; returns the time, s. */
    step(n = 1, dt = 1 / 60) {
      viewer.step(n, dt);
      viewer.showMeasuredPeriod();
      viewer.draw();
      return viewer.player.time;
    },

    /** Opens a file's text as if dropped (role "main" or "blend"); resolves to the state. */
    async loadText(name, text, role = "main") {
      await viewer.open(name, text, role);
      viewer.draw();
      return hooks.state();
    },

    /** Sets a control as a user would (names: see controls.js; noise also "calibrated"/"off"). */
    async setSlider(name, value) {
      await viewer.panel.set(name, value);
      return hooks.state();
    },

    /** Presses the push button. */
    push() {
      document.getElementById("push").click();
      return hooks.state();
    },

    /**
     * Shows or hides a figure ("generated" or "captured") and redraws; returns the box on
     * the canvas of its joints, CSS px from the canvas's top left: {left, top, right, bottom}.
     */
    showFigure(role, visible) {
      const figure = viewer.figures[role];
      figure.group.visible = visible;
      viewer.draw();
      const { camera, canvas } = viewer.stage;
      figure.group.updateMatrixWorld(true);
      const v = new Vector3();
      const box = { left: Infinity, top: Infinity, right: -Infinity, bottom: -Infinity };
      for (const bone of figure.bones) {
        v.setFromMatrixPosition(bone.matrixWorld).project(camera);
        const [x, y] = [((v.x + 1) / 2) * canvas.clientWidth, ((1 - v.y) / 2) * canvas.clientHeight];
        Object.assign(box, { left: Math.min(box.left, x), right: Math.max(box.right, x) });
        Object.assign(box, { top: Math.min(box.top, y), bottom: Math.max(box.bottom, y) });
      }
      return box;
    },

    /**
     * Where the floor point (x, z, file units of the generated character's frame) is drawn
     * now: [clientX, clientY] of the page, for a real click there.
     */
    pageAtGround(x, z) {
      const point = viewer.figures.generated.coreToScene([x, 0, z]);
      point.y = 0;
      return viewer.stage.pageAt(point);
    },

    /** The take recorded since the player started, as BVH text (what the export button downloads). */
    exportTake: () => viewer.takeBvh(),

    /** The model file (JSON) of the main model, or of the blend partner. */
    modelJson: (role = "main") => (role === "main" ? viewer.main : viewer.partner)?.json ?? null,

    /** What the tests read; pose arrays are plain numbers (doubles, exact). */
    state() {
      const player = viewer.player;
      const main = viewer.main;
      const text = (id) => document.getElementById(id)?.textContent ?? null;
      return {
        clipName: viewer.capture?.name ?? null,
        modelName: main?.name ?? null,
        blendName: viewer.partner?.name ?? null,
        error: viewer.error,
        errorShown: text("error"),
        status: text("status"),
        fitting: viewer.fitting > 0,
        fitsIn: viewer.fitter.worker ? "worker" : "page",
        inspect: viewer.capture?.inspect ?? null,
        modelPeriod: main?.model.period ?? null,
        report: main?.info.report ?? null,
        shown: { inspectPeriod: text("inspect-period"), modelPeriod: text("model-period"), verdict: text("verdict") },
        measuredPeriod: viewer.meter ? viewer.showMeasuredPeriod() : null,
        measuredFrames: viewer.meter?.frames ?? 0,
        flexion: main ? viewer.flexion() : null,
        plotted: main
          ? {
              channel: viewer.plotted,
              label: viewer.plot.label,
              unit: viewer.plot.unit,
              last: viewer.plot.samples.at(-1) ?? null,
            }
          : null,
        controls: viewer.panel.values(),
        seed: viewer.seed,
        time: player?.time ?? null,
        frames: viewer.frames ?? 0,
        captureFrame: viewer.captureFrame ?? null,
        pose: player && {
          rotations: plain(player.rotations(0)),
          root: plain(player.rootPosition(0)),
          outputs: plain(player.outputs(0)),
          world: plain(player.worldPositions(0)),
          drawn: viewer.figures.generated.drawnPositions(),
        },
        calls: viewer.calls ?? [],
        steering: player && {
          heading: player.heading(0),
          yawRate: player.yawRate(0),
          targetHeading: viewer.targetHeading,
          goal: viewer.goal ?? null,
          speedRange: viewer.speedRange,
          headingShown: text("heading"),
          feetShown: text("feet"),
          contacts: Array.from(player.footContacts(0), Boolean),
          markers: viewer.figures.generated.markers?.map((m) => m.material.color.getHex()) ?? null,
        },
        crowd: viewer.crowd && {
          count: viewer.crowd.count,
          time: viewer.crowd.player.time,
          roots: plain(viewer.crowd.player.allRootPositions()),
          paths: viewer.crowd.paths.map(({ shape, points }) => ({ shape, points: plain(points) })),
          figures: viewer.stage.figures.length,
        },
      };
    },
  };
  window.cpgTest = hooks;
}
