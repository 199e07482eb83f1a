// The model view is the core's, the same in both bindings: the wasm core's model.view()
// is the Python binding's Model.view() for the same model file, and the main channel of
// each hip and knee is the one `cpgmotion fit` prints for that role.

import { test } from "node:test";
import assert from "node:assert/strict";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { core, mocap, noMocap, noVenv, runVenv } from "./support.mjs";

const WALK = path.join(mocap, "walk/cmu_02_01_walk.bvh");
/** A role's line of the fit summary: "  hip_l   LeftUpLeg.rx   1.234 deg (Fourier ...". */
const REPORT_LINE = /^ {2}(\w+)\s+(\S+)\s+[0-9.]+ deg \(Fourier/;

test(
  "the view's main channel of each role is the channel cpgmotion fit prints, in both bindings",
  { skip: noVenv() || noMocap() },
  () => {
    const dir = mkdtempSync(path.join(tmpdir(), "cpgmotion-view-"));
    try {
      const file = path.join(dir, "walk.json");
      const printed = runVenv("cpgmotion", ["fit", WALK, "-o", file]);
      const lines = Object.fromEntries(
        printed
          .split("\n")
          .map((l) => REPORT_LINE.exec(l))
          .filter(Boolean)
          .map((m) => [m[1], m[2]]),
      );
      const text = readFileSync(file, "utf8");
      const model = core.Model.fromJson(text, "walk.json");
      const view = JSON.parse(model.view());
      // The summary has a line for each role the view lists, in its order.
      assert.deepStrictEqual(Object.keys(lines), view.flexion_roles);
      assert.equal(lines.hip_l, "LeftUpLeg.rx");
      const names = model.channelNames();
      for (const [role, channel] of Object.entries(lines)) {
        assert.equal(names[view.main_channels[role]], channel, role);
        assert.equal(view.channels[view.main_channels[role]].name, channel, role);
      }
      // The Python binding's view of the same file, exact numbers (JSON doubles read back as they were).
      const code =
        "import json, sys\nfrom cpgmotion import load_model\nprint(json.dumps(load_model(sys.argv[1]).view()))";
      const native = JSON.parse(runVenv("python", ["-c", code, file]));
      assert.deepStrictEqual(view, native);
      model.free();
    } finally {
      rmSync(dir, { recursive: true, force: true });
    }
  },
);

test("the view's units and factors are the report's, its tonics the model file's", () => {
  const model = core.Model.fit(core.Clip.syntheticWalk(), "auto", false);
  const view = JSON.parse(model.view());
  const report = JSON.parse(model.report());
  const file = JSON.parse(model.toJson());
  assert.deepStrictEqual(
    view.channels.map((c) => c.unit),
    report.channels.map((c) => c.unit),
  );
  for (const c of view.channels) assert.equal(c.factor, c.unit.startsWith("deg") ? 180 / Math.PI : 1, c.name);
  assert.deepStrictEqual(
    view.controllers,
    file.network.controllers.map(({ name, tonic }) => ({ name, tonic })),
  );
  assert.deepStrictEqual(view.roles, file.roles);
  model.free();
});
