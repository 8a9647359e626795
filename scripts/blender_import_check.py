"""Import a GLB in Blender (headless) and print what its armature looks like.

    blender -b --factory-startup --python scripts/blender_import_check.py -- FILE.glb

Prints the armature's bone names (parents first), the mesh's vertex count,
whether the mesh has an Armature modifier bound to that armature, how many
vertex groups it has and whether each bone that should move vertices has a
group; then, with the importer's default bone heuristic, how far each bone
with children points off the nearest of them (the angle between the bone's
Y axis and the line from its head to that child's head: the median, the
largest, and every bone past 10 degrees); then `blender import: ok` or
`blender import: FAILED: ...`. Exit code 1 on failure (a bone 45 degrees or
more off its children is one). A manual check: CI does not depend on Blender.
"""

import math
import sys

import numpy

# Debian's Blender 3.4 importer uses numpy.bool, removed in numpy 1.24.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

import bpy  # noqa: E402


def main():
    argv = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
    if len(argv) != 1:
        print("usage: blender -b --factory-startup --python blender_import_check.py -- FILE.glb")
        return 2
    bpy.ops.wm.read_factory_settings(use_empty=True)
    result = bpy.ops.import_scene.gltf(filepath=argv[0])
    if "FINISHED" not in result:
        print(f"blender import: FAILED: the importer returned {result}")
        return 1
    armatures = [o for o in bpy.data.objects if o.type == "ARMATURE"]
    meshes = [o for o in bpy.data.objects if o.type == "MESH"]
    if len(armatures) != 1 or not meshes:
        print(f"blender import: FAILED: {len(armatures)} armatures, {len(meshes)} meshes")
        return 1
    arm = armatures[0]
    bones = list(arm.data.bones)
    print(f"armature '{arm.name}': {len(bones)} bones")
    for b in bones:
        parent = b.parent.name if b.parent else "-"
        print(f"  {b.name}  (parent {parent}, head {tuple(round(x, 3) for x in b.head_local)})")
    problems = []
    for mesh in meshes:
        mods = [m for m in mesh.modifiers if m.type == "ARMATURE"]
        bound = any(m.object == arm for m in mods)
        groups = {g.name for g in mesh.vertex_groups}
        print(
            f"mesh '{mesh.name}': {len(mesh.data.vertices)} vertices, armature modifier: "
            f"{'yes' if bound else 'no'}, vertex groups: {len(groups)}"
        )
        if not bound:
            problems.append(f"mesh '{mesh.name}' has no Armature modifier on the armature")
        # Vertices carry weights: count the vertices with at least one group.
        weighted = sum(1 for v in mesh.data.vertices if len(v.groups) > 0)
        print(f"  vertices with weights: {weighted} of {len(mesh.data.vertices)}")
        if weighted < len(mesh.data.vertices):
            problems.append(f"{len(mesh.data.vertices) - weighted} vertices without weights")
        missing = [b.name for b in bones if b.children and b.name not in groups]
        if missing:
            print(f"  bones with children but no vertex group: {', '.join(missing)}")
    offs = []
    for b in bones:
        if not b.children:
            continue
        axis = b.matrix_local.to_3x3().col[1].normalized()
        angles = []
        for c in b.children:
            d = c.head_local - b.head_local
            if d.length > 1e-9:
                angles.append(math.degrees(axis.angle(d.normalized())))
        if angles:
            offs.append((min(angles), b.name))
    if offs:
        ordered = sorted(a for a, _ in offs)
        median = ordered[len(ordered) // 2]
        worst = max(offs)
        print(f"bone axes off their children: median {median:.1f} deg, largest {worst[0]:.1f} deg ({worst[1]})")
        for angle, name in sorted(offs, reverse=True):
            if angle > 10.0:
                print(f"  {name}: {angle:.1f} deg")
        if worst[0] >= 45.0:
            problems.append(f"bone {worst[1]} points {worst[0]:.0f} degrees off its children")
    if problems:
        print("blender import: FAILED: " + "; ".join(problems))
        return 1
    print("blender import: ok")
    return 0


sys.exit(main())
