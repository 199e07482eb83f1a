"""Run by Blender: import a BVH with Blender's own importer and print, as one JSON line,
its bones, frame rate, key count and the world position of every bone's head at a frame.

Usage: blender -b --factory-startup --python blender_reads.py -- FILE.bvh FRAME
"""

import builtins
import json
import sys

import bpy

# Debian's Blender 3.4 runs on Python 3.11, where open() no longer takes mode 'U', which
# its BVH importer still passes: the letter is dropped, the importer is unchanged.
_open = builtins.open
builtins.open = lambda file, mode="r", *args, **kwargs: _open(file, mode.replace("U", ""), *args, **kwargs)

path, frame = sys.argv[sys.argv.index("--") + 1], int(sys.argv[sys.argv.index("--") + 2])
bpy.ops.import_anim.bvh(filepath=path, update_scene_fps=True, update_scene_duration=True)
armature = bpy.context.object
scene = bpy.context.scene
scene.frame_set(scene.frame_start + frame)
action = armature.animation_data.action
print(
    "BLENDER "
    + json.dumps(
        {
            "names": [b.name for b in armature.data.bones],
            "parents": [b.parent.name if b.parent else None for b in armature.data.bones],
            "fps": scene.render.fps / scene.render.fps_base,
            "keys": max(len(c.keyframe_points) for c in action.fcurves),
            "heads": [list(armature.matrix_world @ armature.pose.bones[b.name].head) for b in armature.data.bones],
        }
    )
)
