"""Run by Blender: import a glTF file with Blender's own glTF importer and print, as one
JSON line, its armature's bones, the scene's frame rate, the action's key count and frame
range, and the world position of every bone's head at the action's first frame plus
FRAME.

Usage: blender -b --factory-startup --python blender_reads_gltf.py -- FILE FRAME
"""

import json
import sys

import bpy
import numpy

# Debian's Blender 3.4 glTF importer still uses numpy.bool, an alias that Debian's numpy
# 1.24 no longer has: it is put back (as the builtin it was), the importer is unchanged.
numpy.bool = bool

path, frame = sys.argv[sys.argv.index("--") + 1], int(sys.argv[sys.argv.index("--") + 2])
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
armature = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
scene = bpy.context.scene
action = armature.animation_data.action
start, end = action.frame_range
scene.frame_set(int(round(start)) + frame)
print(
    "BLENDER "
    + json.dumps(
        {
            "names": [b.name for b in armature.data.bones],
            "parents": [b.parent.name if b.parent else None for b in armature.data.bones],
            "fps": scene.render.fps / scene.render.fps_base,
            "keys": max(len(c.keyframe_points) for c in action.fcurves),
            "range": [start, end],
            "heads": [list(armature.matrix_world @ armature.pose.bones[b.name].head) for b in armature.data.bones],
        }
    )
)
