// What the browser tests and the bench share: the real `cpgmotion view` server, Debian's
// Chromium driven by playwright-core (a fresh profile each time), the page's test hooks,
// exact doubles, and the Python side (the native binding) for comparisons.
import { spawn, spawnSync } from "node:child_process";
import { existsSync } from "node:fs";
import { mkdtemp, rm } from "node:fs/promises";
import { tmpdir } from "node:os";
import { dirname, join, resolve } from "node:path";
import { after, before } from "node:test";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";

export const REPO = resolve(dirname(fileURLToPath(import.meta.url)), "../../..");
export const MOCAP = resolve(REPO, "../shared/mocap");
export const CPGMOTION = join(REPO, ".venv/bin/cpgmotion");
export const PYTHON = join(REPO, ".venv/bin/python");
export const CHROMIUM = "/usr/bin/chromium";
export const CHROMIUM_ARGS = [
  "--headless",
  "--no-sandbox",
  "--disable-gpu",
  "--enable-unsafe-swiftshader",
  "--disable-background-networking",
  "--disable-component-update",
  "--disable-sync",
  "--no-first-run",
];

/** A clip of ../shared/mocap, or null (with the reason to skip) when the folder is absent. */
export function mocapClip(relative) {
  const path = join(MOCAP, relative);
  return existsSync(path) ? path : null;
}
export const NO_MOCAP = `../shared/mocap is absent (${MOCAP}): real-clip tests skipped`;

/**
 * Starts `cpgmotion view --no-open --port 0 [files]` and reads the URL it prints.
 * @returns {Promise<{url: string, stop: () => Promise<void>}>}
 */
export function startServer(files = []) {
  const child = spawn(CPGMOTION, ["view", "--no-open", "--port", "0", ...files], { stdio: ["ignore", "pipe", "pipe"] });
  let stdout = "";
  let stderr = "";
  child.stderr.on("data", (d) => (stderr += d));
  const stop = () =>
    new Promise((done) => {
      if (child.exitCode !== null) return done();
      child.once("exit", () => done());
      child.kill("SIGTERM");
    });
  return new Promise((resolveUrl, reject) => {
    const timer = setTimeout(() => reject(new Error(`cpgmotion view printed no URL in 30 s: ${stderr}`)), 30_000);
    child.stdout.on("data", (d) => {
      stdout += d;
      const match = /^cpgmotion viewer: (http:\/\/127\.0\.0\.1:\d+\/)$/m.exec(stdout);
      if (match) {
        clearTimeout(timer);
        resolveUrl({ url: match[1], stop });
      }
    });
    child.once("exit", (code) => {
      clearTimeout(timer);
      reject(new Error(`cpgmotion view exited with ${code}: ${stderr.trim()}`));
    });
  });
}

/** Chromium with a fresh profile (a temporary --user-data-dir, removed by close()). */
export async function launchBrowser() {
  if (!existsSync(CHROMIUM)) {
    throw new Error(`${CHROMIUM} is missing: apt-get install -y chromium (make test installs it)`);
  }
  const profile = await mkdtemp(join(tmpdir(), "cpgmotion-chromium-"));
  // playwright passes the profile as --user-data-dir itself (it refuses the flag in args).
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    args: CHROMIUM_ARGS,
    viewport: { width: 1200, height: 800 },
  });
  return {
    context,
    async close() {
      await context.close();
      await rm(profile, { recursive: true, force: true });
    },
  };
}

/**
 * Opens `url` (with ?test) in a new page and waits for the viewer's first motion.
 * @returns {Promise<{page, errors: string[], state: object}>}  errors: console errors and uncaught exceptions
 */
export async function openViewer(context, url, query = "?test") {
  const page = await context.newPage();
  const errors = [];
  page.on("console", (message) => {
    if (message.type() === "error") errors.push(message.text());
  });
  page.on("pageerror", (error) => errors.push(error.message));
  await page.goto(url + query);
  await page.waitForFunction(() => window.cpgTest && !window.cpgTest.pending, null, { timeout: 60_000 });
  const failed = await page.evaluate(() => window.cpgTest.failed ?? null);
  if (failed) throw new Error(failed);
  const state = await page.evaluate(() => window.cpgTest.ready);
  return { page, errors, state };
}

/**
 * Registers, in the current test file or describe block, hooks that start `cpgmotion view`
 * on `files`, a browser and the viewer page before its tests and stop them after.
 * @returns {{server, browser, viewer}} filled in by the before hook
 */
export function viewerSession(files = []) {
  const session = { server: null, browser: null, viewer: null };
  before(async () => {
    session.server = await startServer(files);
    session.browser = await launchBrowser();
    session.viewer = await openViewer(session.browser.context, session.server.url);
  });
  after(async () => {
    await session.browser?.close();
    await session.server?.stop();
  });
  return session;
}

/** The page's hooks: `hook(page, "step", 60, 1/60)` runs window.cpgTest.step(60, 1/60) there. */
export function hook(page, name, ...args) {
  return page.evaluate(([n, a]) => window.cpgTest[n](...a), [name, args]);
}

/** The 64 bits of a double as 16 hex digits (little-endian bytes, as Python's struct '<d'). */
export function bitsOf(x) {
  const view = new DataView(new ArrayBuffer(8));
  view.setFloat64(0, x, true);
  return Array.from(new Uint8Array(view.buffer), (b) => b.toString(16).padStart(2, "0")).join("");
}

/** Runs a Python script with the repository's venv, `input` as JSON on stdin; its stdout parsed as JSON. */
export function python(script, input) {
  const result = spawnSync(PYTHON, ["-c", script], {
    input: JSON.stringify(input),
    encoding: "utf8",
    maxBuffer: 1 << 28,
  });
  if (result.status !== 0) throw new Error(`python failed (${result.status}): ${result.stderr}`);
  return JSON.parse(result.stdout);
}

/** Runs the `cpgmotion` CLI; {status, stdout, stderr}. */
export function cli(...args) {
  return spawnSync(CPGMOTION, args, { encoding: "utf8", maxBuffer: 1 << 28 });
}
