"""The native side of the wasm determinism tests: runs a plan (JSON on stdin) through the
Python binding and prints JSON with the fitted models' files and the exact bits of every
pose (hex of little-endian doubles), for poses.test.mjs to replay in wasm.

Plan: {"models": [CLIP_PATH or null for the synthetic walk, ...] (the first is played, a
second is blended toward), "characters": N, "seed": S, "frame_time": s, "frames": F,
"controls": [{"frame": f, "call": "set_speed", "args": [...]}, ...] (applied before the
advance of frame f), "take": {"seconds": s, "fps": r, "speed": x, "seed": S} or null}.
Output: {"models": [model JSON text, ...], "poses": [{"rotations", "roots", "outputs"}
per frame, hex], "take": BVH text of synth_take or null}.
"""

import json
import sys

from cpgmotion import Player, fit, read_bvh
from cpgmotion._native import synth_take, synthetic_walk


def main() -> None:
    plan = json.load(sys.stdin)
    models = [fit(synthetic_walk() if clip is None else read_bvh(clip)) for clip in plan["models"]]
    player = Player(models[0], models[1] if len(models) > 1 else None, plan["characters"], plan["seed"])
    controls = plan["controls"]
    poses = []
    for frame in range(plan["frames"]):
        for c in controls:
            if c["frame"] == frame:
                getattr(player, c["call"])(*c["args"])
        player.advance(plan["frame_time"])
        poses.append({
            "rotations": player.rotations().tobytes().hex(),
            "roots": player.root_positions().tobytes().hex(),
            "outputs": player.outputs().tobytes().hex(),
        })
    take = plan.get("take")
    take_bvh = None
    if take:
        motion = synth_take(models[0], take["seconds"], take["fps"], seed=take["seed"], speed=take["speed"])
        take_bvh = motion.to_bvh()
    json.dump({"models": [m.to_json() for m in models], "poses": poses, "take": take_bvh}, sys.stdout)


if __name__ == "__main__":
    main()
