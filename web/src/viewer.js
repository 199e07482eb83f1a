// The viewer: what is loaded (clip, model, blend partner), the player of the generated
// character, and how controls, frames and drawing reach it. Every number of the motion
// comes from the core; this module only sequences calls and shows their results.
import { Clip, Model, Player, messageOf } from "./core.js";
import { ControlPanel, TONIC_GROUPS } from "./controls.js";
import { Crowd } from "./crowd.js";
import { isModelFile } from "./files.js";
import { Fitter } from "./fitter.js";
import { describeModel, meanCycleAt } from "./modelinfo.js";
import { showFit, showInspect } from "./panels.js";
import { PeriodMeter } from "./period.js";
import { LivePlot } from "./plot.js";
import { Figure, poseExtent } from "./skeleton.js";
import { HEADING_STEP, contactText, steeringKey, steppedSpeed, wrapDegrees } from "./steering.js";

/** Frame time of the live loop and of recorded takes, s. */
export const FRAME_TIME = 1 / 60;
/** A take restarts after this many frames (10 minutes), so memory stays bounded. */
const MAX_TAKE_FRAMES = 10 * 60 * 60;
const NAME_OF_EMBEDDED_WALK = "embedded walk (synthetic)";
/** Colours of a foot's marker: planted, swinging. */
const FOOT_COLORS = { planted: 0x2a9d4a, swinging: 0xb8bec6 };
/** The joints whose markers show the feet's contacts (left, right: the order of footContacts). */
const FOOT_ROLES = ["ankle_l", "ankle_r"];

/** A fitted or loaded model with what the page reads from it. */
class Loaded {
  constructor(name, model, json, fitMs = null) {
    this.name = name;
    this.model = model;
    this.json = json;
    this.fitMs = fitMs;
    this.info = describeModel(model);
  }
}

export class Viewer {
  /**
   * @param {object} options  stage (Stage or null: nothing drawn), seed (of the natural
   *   variation), logCalls (keep the log of player calls, for tests)
   */
  constructor({ stage, seed = 1, logCalls = false }) {
    this.stage = stage;
    this.seed = seed;
    this.logCalls = logCalls;
    this.fitter = new Fitter();
    this.panel = new ControlPanel((name, values) => this.controlChanged(name, values));
    this.plot = new LivePlot(document.getElementById("plot"));
    this.dom = {
      error: document.getElementById("error"),
      status: document.getElementById("status"),
      progress: document.getElementById("fit-progress"),
      inspect: document.getElementById("inspect"),
      fit: document.getElementById("fit"),
      measured: document.getElementById("measured-period"),
      blendName: document.getElementById("blend-name"),
      take: document.getElementById("take"),
      heading: document.getElementById("heading"),
      feet: document.getElementById("feet"),
    };
    this.capture = null; // {name, clip (Clip or null), inspect (object or null)}
    this.main = null; // Loaded
    this.partner = null; // Loaded: the blend partner
    this.player = null;
    this.crowd = null; // Crowd, while the crowd mode is on
    this.figures = { generated: null, captured: null };
    this.error = "";
    this.loadToken = 0;
    this.fitting = 0;
  }

  // ---- loading ---------------------------------------------------------------------

  /**
   * Opens a file's text: a clip (BVH: inspected, then fitted) or a model (JSON), as the
   * main motion or (role "blend") as the style to blend with. On any error the page
   * shows the core's one-line message and keeps playing what it played. Resolves to
   * true when the file is playing.
   */
  async open(name, text, role = "main") {
    const token = role === "main" ? ++this.loadToken : this.loadToken;
    try {
      const loaded = await this.load(name, text, role);
      if (!loaded) return false;
      if (token !== this.loadToken) {
        loaded.model.model.free();
        loaded.capture?.clip?.free();
        return false; // another file was opened meanwhile
      }
      try {
        if (role === "main") this.install(loaded.capture, loaded.model);
        else this.installPartner(loaded.model);
      } catch (error) {
        loaded.capture?.clip?.free();
        loaded.model.model.free();
        throw error;
      }
      this.showError("");
      return true;
    } catch (error) {
      const message = messageOf(error);
      this.showError(message.startsWith(name) ? message : `${name}: ${message}`);
      return false;
    } finally {
      this.showStatus("");
    }
  }

  /** Opens the embedded demo walk (the core's synthetic clip). */
  openEmbeddedWalk() {
    return this.open(NAME_OF_EMBEDDED_WALK, null);
  }

  /** Parses (and fits) a file into {capture, model}; throws the core's message. */
  async load(name, text, role) {
    if (text !== null && isModelFile(name)) {
      const model = Model.fromJson(text, name);
      return { capture: { name, clip: null, inspect: null }, model: new Loaded(name, model, text) };
    }
    const clip = text === null ? Clip.syntheticWalk() : Clip.fromBvh(text, name);
    const inspect = JSON.parse(clip.inspect());
    let json;
    const started = performance.now();
    this.fitting += 1;
    try {
      this.showStatus(`fitting ${name}${role === "blend" ? " (blend)" : ""}...`);
      json = await this.fitter.fit({ name, text }, (done, total) => this.showProgress(done, total));
    } catch (error) {
      clip.free();
      throw error;
    } finally {
      this.fitting -= 1;
      this.showProgress(null);
    }
    const fitMs = performance.now() - started;
    const model = Model.fromJson(json, name);
    if (role === "blend") clip.free();
    return {
      capture: role === "main" ? { name, clip, inspect } : null,
      model: new Loaded(name, model, json, fitMs),
    };
  }

  /** Makes `capture` and `model` the ones shown, with a new player; frees the previous ones. */
  install(capture, model) {
    // Everything that can fail first, so a failure changes nothing.
    let player = this.makePlayer(model, this.partner);
    if (!player) {
      player = this.makePlayer(model, null, true);
      // The partner does not fit the new model's skeleton: drop the blend.
      this.partner?.model.free();
      this.partner = null;
      this.showPartner();
    }
    this.capture?.clip?.free();
    this.main?.model.free();
    this.capture = capture;
    this.main = model;
    this.start(player);
    const tonic = Object.fromEntries(
      Object.entries(TONIC_GROUPS).map(([g, c]) => [
        g,
        model.info.controllers.find((x) => x.name === c)?.tonic ?? [1, 1],
      ]),
    );
    this.fitted = tonic; // the model's own tonic per group: the sliders' start
    this.panel.reset({ tonic });
    this.panel.setOptions(
      "pushController",
      model.info.controllers.map(({ name }) => [name, name]),
      "hip_l",
    );
    const flexion = this.flexion();
    const plotted = flexion.knee_l ?? 0;
    this.panel.setOptions(
      "plotChannel",
      model.info.channels.map((c, i) => [String(i), c]),
      String(plotted),
    );
    this.plotChannel(plotted);
    showInspect(this.dom.inspect, capture.name, capture.inspect);
    showFit(this.dom.fit, model.info, model.fitMs, flexion);
    // The speed keys and slider stay in what this model plays (inside, on the slider's grid).
    const [lo, hi] = this.player.speedRange;
    this.speedRange = [Math.ceil(lo * 100) / 100, Math.floor(hi * 100) / 100];
    this.panel.setRange("speed", ...this.speedRange);
    if (this.crowd) this.startCrowd(this.panel.values().crowdCount);
  }

  /** Loads `model` as the style to blend with (same skeleton): a new player holding both. */
  installPartner(model) {
    const player = this.makePlayer(this.main, model);
    if (!player) throw new Error(this.lastPlayerError);
    this.partner?.model.free();
    this.partner = model;
    this.start(player);
    this.reapplyControls();
    this.showPartner();
  }

  /** A player of `main` (blending toward `partner`), or null when the core refuses the pair. */
  makePlayer(main, partner, mustWork = false) {
    try {
      return new Player(main.model, partner?.model ?? null, 1, this.seed);
    } catch (error) {
      if (mustWork) throw error;
      this.lastPlayerError = messageOf(error);
      return null;
    }
  }

  /** Starts `player` from time 0: recording its take, measuring its period, drawing it. */
  start(player) {
    this.player?.free();
    this.player = player;
    this.calls = [];
    this.frames = 0;
    this.takeFrames = 0;
    this.cyclePhase = 0; // the captured mean cycle's phase drawn beside the output, cycles
    this.targetHeading = null; // degrees, once a turn key is pressed; null while free or on a path
    this.call("setFootLock", this.panel.read("footLock"));
    this.player.startRecording(1 / FRAME_TIME);
    const flexion = Object.values(this.flexion());
    this.meter = new PeriodMeter(flexion);
    this.buildFigures();
    this.plot.samples = [];
    this.pose();
  }

  /**
   * The main channels of the roles the core lists (the hip and knee flexions) that the
   * main model has, by role: the period is measured on them and the fit panel shows them.
   */
  flexion() {
    const { flexionRoles, mainChannels } = this.main.info;
    return Object.fromEntries(flexionRoles.filter((r) => r in mainChannels).map((r) => [r, mainChannels[r]]));
  }

  buildFigures() {
    const model = this.main.model;
    const extent = poseExtent(this.player.worldPositions(0));
    const thickness = extent.height * 0.012;
    const generated = new Figure(model.jointNames(), model.parents(), model.offsets(), {
      color: 0xe07020,
      thickness,
      travelJoint: model.travelJoint,
    });
    const clip = this.capture?.clip;
    const captured = clip
      ? new Figure(clip.jointNames(), clip.parents(), clip.offsets(), {
          color: 0x3a6ea5,
          opacity: 0.85,
          thickness,
          travelJoint: clip.travelJoint,
        })
      : null;
    const roles = this.main.info.roles;
    const feet = FOOT_ROLES.map((r) => model.jointNames().indexOf(roles[r]));
    if (feet.every((j) => j >= 0)) generated.addMarkers(feet, thickness * 2.2);
    this.extent = extent;
    this.look = { color: 0xe07020, thickness, travelJoint: model.travelJoint };
    this.figures = { generated, captured };
    if (!this.crowd) this.stage?.show(captured ? [generated, captured] : [generated], extent);
  }

  showPartner() {
    this.panel.enableBlend(Boolean(this.partner));
    this.dom.blendName.textContent = this.partner
      ? `blending with ${this.partner.name}`
      : "no second clip or model loaded";
  }

  // ---- controls ----------------------------------------------------------------------

  /**
   * A call of the player, logged when asked (the tests replay the log through the Python
   * binding): [method, ...args], a run of advances of one frame time as ["advance", dt, count].
   */
  call(method, ...args) {
    const result = this.player[method](...args);
    if (!this.logCalls) return result;
    const last = this.calls[this.calls.length - 1];
    if (method === "advance" && last?.[0] === "advance" && last[1] === args[0]) last[2] += 1;
    else this.calls.push(method === "advance" ? ["advance", args[0], 1] : [method, ...args]);
    return result;
  }

  async controlChanged(name, values) {
    try {
      await this.applyControl(name, values);
      this.showError("");
    } catch (error) {
      this.showError(messageOf(error));
    }
  }

  async applyControl(name, values) {
    if (!this.player) return;
    const [group, part] = name.split(".");
    if (name === "speed") this.call("setSpeed", 0, values.speed, 0);
    else if (group in TONIC_GROUPS && part) this.call("setTonic", 0, group, ...values.tonic[group], 0);
    else if (name === "noise" || name === "noiseCalibrated") await this.applyNoise(values.noise);
    else if ((name === "blend" || name === "blendTime") && this.partner) {
      this.call("setBlend", 0, values.blend, values.blendTime);
    } else if (name === "plotChannel") this.plotChannel(Number(values.plotChannel));
    else if (name === "inPlace") this.pose();
    else if (name === "footLock") {
      this.call("setFootLock", values.footLock);
      this.crowd?.player.setFootLock(values.footLock);
    } else if (name === "crowd" || (name === "crowdCount" && values.crowd)) {
      if (values.crowd) this.startCrowd(values.crowdCount);
      else this.stopCrowd();
    }
  }

  async applyNoise(noise) {
    if (noise === "calibrated") {
      // The first calibrated noise runs the calibration (trial takes): say so first.
      this.showStatus("calibrating the noise to the clip's variability...");
      await new Promise((resolve) => setTimeout(resolve, 0));
      try {
        this.call("setNoise", 0, "calibrated");
      } finally {
        this.showStatus("");
      }
    } else this.call("setNoise", 0, noise === 0 ? "off" : noise);
  }

  /** After a new player (blend partner loaded): the controls shown take effect again. */
  reapplyControls() {
    const v = this.panel.values();
    if (v.speed !== 1) this.call("setSpeed", 0, v.speed, 0);
    for (const [g, [c1, c2]] of Object.entries(v.tonic)) {
      const [f1, f2] = this.fitted[g];
      if (c1 !== f1 || c2 !== f2) this.call("setTonic", 0, g, c1, c2, 0);
    }
    if (v.noise !== 0) this.call("setNoise", 0, v.noise);
    if (v.blend !== 0 && this.partner) this.call("setBlend", 0, v.blend, v.blendTime);
  }

  // ---- steering and the crowd ------------------------------------------------------

  /**
   * A key pressed on the page: the turn keys move the target heading by HEADING_STEP, the
   * speed keys the speed by SPEED_STEP (within the model's range). Returns whether the key
   * steers (the page then keeps it from scrolling); errors are shown, not thrown.
   */
  key(key) {
    const steering = steeringKey(key);
    if (!steering || !this.player || this.crowd) return Boolean(steering);
    const [what, direction] = steering;
    try {
      if (what === "turn") {
        const from = this.targetHeading ?? this.player.heading(0);
        this.targetHeading = wrapDegrees(from + direction * HEADING_STEP);
        this.call("setHeading", 0, this.targetHeading);
        this.stage?.markGoal(null);
        this.walkThroughScene();
      } else {
        const speed = steppedSpeed(this.panel.read("speed"), direction, this.speedRange);
        this.panel.set("speed", speed);
      }
      this.showError("");
    } catch (error) {
      this.showError(messageOf(error));
    }
    return true;
  }

  /**
   * A click on the view at the page point (clientX, clientY): the generated character
   * walks from where it is to the floor point under it (a path of two points). Returns
   * the goal [x, z] in file units, or null when the click missed the floor.
   */
  walkTo(clientX, clientY) {
    if (!this.player || !this.stage || this.crowd) return null;
    try {
      const point = this.stage.groundAt(clientX, clientY);
      if (!point) return null;
      // Taken in the figure's frame as drawn now (in place or not), before it travels.
      const figure = this.figures.generated;
      const goal = figure.groundToCore(point);
      const root = this.player.rootPosition(0);
      this.call("setPath", 0, [root[0], root[2], ...goal], false);
      this.targetHeading = null;
      this.goal = goal;
      this.walkThroughScene();
      this.stage.markGoal(figure.coreToScene([goal[0], 0, goal[1]]).setY(0));
      this.showError("");
      return goal;
    } catch (error) {
      this.showError(messageOf(error));
      return null;
    }
  }

  /** Steering needs the figure to travel: unticks "in place" (and poses again) if it was ticked. */
  walkThroughScene() {
    if (!this.panel.read("inPlace")) return;
    this.panel.write("inPlace", false);
    this.pose();
  }

  /** Shows a crowd of `count` characters on their looping paths instead of the two figures. */
  startCrowd(count) {
    const crowd = new Crowd(this.main.model, {
      count,
      seed: this.seed,
      footLock: this.panel.read("footLock"),
      unit: this.extent.height,
      look: this.look,
    });
    this.crowd?.dispose();
    this.crowd = crowd;
    this.stage?.markGoal(null);
    this.stage?.showCrowd(crowd.figures, crowd.cells, this.extent, crowd.span);
    crowd.pose();
  }

  /** Back from the crowd to the generated and captured figures. */
  stopCrowd() {
    if (!this.crowd) return;
    this.crowd.dispose();
    this.crowd = null;
    this.stage?.resetView();
    const { generated, captured } = this.figures;
    this.stage?.show(captured ? [generated, captured] : [generated], this.extent);
    this.pose();
  }

  /** Pushes the chosen controller by the chosen multiple of its amplitude. */
  push() {
    const { pushController, pushTheta } = this.panel.values();
    try {
      this.call("push", 0, pushController, pushTheta, 0);
      this.showError("");
    } catch (error) {
      this.showError(messageOf(error));
    }
  }

  plotChannel(c) {
    const info = this.main.info;
    this.plotted = c;
    this.plot.setChannel(info.channels[c], info.units[c]);
  }

  /** The take recorded since the player started (BVH on the model's skeleton). */
  takeBvh() {
    return this.player.takeBvh();
  }

  get takeName() {
    const base = (this.main?.name ?? "take").replace(/\.(bvh|json)$/i, "").replace(/[^\w.-]+/g, "_");
    return `${base}-take.bvh`;
  }

  // ---- time and drawing --------------------------------------------------------------

  /** Advances the generated character `n` frames of `dt` s, then poses the figures. */
  step(n, dt = FRAME_TIME) {
    if (!this.player) return;
    if (this.crowd) {
      // The crowd replaces the view; the generated character waits meanwhile.
      for (let i = 0; i < n; i += 1) this.crowd.advance(dt);
      this.crowd.pose();
      return;
    }
    const info = this.main.info;
    const speed = this.panel.read("speed");
    for (let i = 0; i < n; i += 1) {
      this.call("advance", dt);
      this.frames += 1;
      this.takeFrames += 1;
      const outputs = this.player.outputs(0);
      this.meter.push(outputs, dt);
      // The captured cycle drawn at the generated motion's nominal phase (time x speed / period).
      this.cyclePhase += (dt * speed) / this.main.model.period;
      const c = this.plotted;
      const captured = meanCycleAt(info, c, this.cyclePhase) * info.factors[c];
      this.plot.push(this.player.time, outputs[c] * info.factors[c], captured);
    }
    if (this.takeFrames > MAX_TAKE_FRAMES) {
      this.player.startRecording(1 / FRAME_TIME);
      this.takeFrames = 0;
    }
    this.pose();
  }

  /** Poses both figures at the player's time (the capture loops through its frames). */
  pose() {
    const { generated, captured } = this.figures;
    const inPlace = this.panel.read("inPlace");
    const root = this.player.rootPosition(0);
    generated.setPose(this.player.rotations(0), 0, root, 0, inPlace);
    const clip = this.capture?.clip;
    if (captured && clip) {
      const first = this.capture.inspect?.t_pose ? 1 : 0; // a synthetic T-pose is not shown
      this.captureFrame = first + (Math.floor(this.player.time * clip.fps + 1e-9) % (clip.frames - first));
      captured.setPose(clip.localRotations(this.captureFrame), 0, clip.rootPosition(this.captureFrame), 0, inPlace);
    }
    this.stage?.follow(root, inPlace);
    this.contacts = Array.from(this.player.footContacts(0), Boolean);
    generated.colorMarkers(this.contacts.map((c) => (c ? FOOT_COLORS.planted : FOOT_COLORS.swinging)));
    this.dom.feet.textContent = `left ${contactText(this.contacts[0])}, right ${contactText(this.contacts[1])}`;
  }

  /** Redraws the scene, the plot and the figures shown in text. */
  draw() {
    this.stage?.render();
    this.plot.draw();
    this.dom.take.textContent = `${(this.takeFrames * FRAME_TIME).toFixed(1)} s recorded`;
    if (!this.player) return;
    const target = this.targetHeading === null ? "" : ` → ${this.targetHeading.toFixed(0)}°`;
    const rate = this.player.yawRate(0);
    this.dom.heading.textContent = `${this.player.heading(0).toFixed(1)}°${target} (turning ${rate.toFixed(1)}°/s)`;
  }

  /** Updates the measured period shown (s; "-" until the window holds enough cycles). */
  showMeasuredPeriod() {
    const period = this.meter.measure();
    this.dom.measured.textContent = Number.isFinite(period) ? `${period.toFixed(4)} s` : "-";
    return period;
  }

  // ---- messages ----------------------------------------------------------------------

  showError(message) {
    this.error = message;
    this.dom.error.textContent = message;
  }

  showStatus(message) {
    this.dom.status.textContent = message;
  }

  showProgress(done, total) {
    const bar = this.dom.progress;
    bar.hidden = done === null;
    if (done !== null) {
      bar.max = total;
      bar.value = done;
      this.showStatus(`fitting: ${done} of ${total} channels`);
    }
  }
}
