"""Run inside Blender (blender -b --factory-startup --python THIS -- FILE.glb): import the
glTF and print, as one JSON line, each mesh object's shape keys and the number of key
frames of the animation's shape-key action."""
import json
import sys

import bpy
import numpy

# Blender 3.4's glTF add-on (Debian 12's Blender) still says numpy.bool, which NumPy 1.24
# removed; the alias restores what it meant.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
result = {"objects": {}, "version": list(bpy.app.version)}
for obj in bpy.data.objects:
    if obj.type != "MESH":
        continue
    keys = obj.data.shape_keys
    entry = {"vertices": len(obj.data.vertices),
             "shape_keys": [k.name for k in keys.key_blocks] if keys else []}
    action = keys.animation_data.action if keys and keys.animation_data else None
    if action is not None:
        entry["keyframes"] = max(len(c.keyframe_points) for c in action.fcurves)
    result["objects"][obj.name] = entry
print("RESULT " + json.dumps(result))
