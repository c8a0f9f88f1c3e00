#!/usr/bin/env bash
# Imports a BVH file with Blender's own importer (background mode, factory settings) and prints
# what a Blender user would see: the bone count, the animation's frame range, the frame time, the pelvis
# height and the lowest toe tip at the first frame (metres, Blender's z up). Exits non-zero when
# the import fails. Needs Blender (`apt-get install blender`); not part of `make test`.
#
# Usage: scripts/check-bvh-blender.sh FILE.bvh
set -euo pipefail
if [ $# -ne 1 ] || [ ! -f "$1" ]; then
    echo "usage: $0 FILE.bvh" >&2
    exit 2
fi
command -v blender >/dev/null || { echo "blender is not installed (apt-get install blender)" >&2; exit 3; }
read -r -d '' script <<'PY' || true
import builtins
import sys
import bpy

# Debian's Blender 3.4 runs on Python 3.11, which dropped the 'rU' mode its importer opens BVH
# files with (io_anim_bvh/import_bvh.py); read them as plain text instead.
plain_open = builtins.open
builtins.open = lambda file, mode="r", *args, **kwargs: plain_open(file, mode.replace("U", ""), *args, **kwargs)

path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_anim.bvh(filepath=path, global_scale=1.0, frame_start=1, use_fps_scale=False,
                        update_scene_fps=True, update_scene_duration=True, rotate_mode="NATIVE",
                        axis_forward="-Z", axis_up="Y")
armature = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
scene = bpy.context.scene
scene.frame_set(scene.frame_start)
world = armature.matrix_world
pelvis = world @ armature.pose.bones["pelvis"].head
toes = [(world @ armature.pose.bones[name].tail).z for name in ("l_foot", "r_foot") if name in armature.pose.bones]
fps = scene.render.fps / scene.render.fps_base
first, last = armature.animation_data.action.frame_range
print(f"blender {bpy.app.version_string}: imported {path}")
print(f"bones: {len(armature.data.bones)}")
print(f"frames: {first:g}-{last:g}")
print(f"frame time: {1.0 / fps:.6f} s ({fps:g} fps)")
print(f"pelvis height at frame {scene.frame_start}: {pelvis.z:.3f} m")
if toes:
    print(f"lowest toe tip at frame {scene.frame_start}: {min(toes):.3f} m")
PY
blender -b --factory-startup --python-exit-code 1 --python-expr "$script" -- "$1" 2>&1 | grep -E "^(blender |bones|frames|frame time|pelvis|lowest)|Error|error" 
exit "${PIPESTATUS[0]}"
