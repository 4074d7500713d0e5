"""Import a .glb or .usd into Blender (``bpy``) and save the evaluated vertices at given times.

Run in its own process by the tests (``python blender_frames.py FILE OUT.npz T0 T1 ...``),
so that Blender's import does not touch the test process.  Each ``T`` is a time in
seconds for a ``.glb`` (the glTF importer keys the animation at ``t * fps`` with the
scene's frame rate) and a time code (= Blender frame) for a ``.usd``/``.usdc`` (the USD
importer maps time codes onto frames one to one).  The output holds, per time, the
world coordinates (float64, metres) of the evaluated (depsgraph) mesh in vertex order,
the number of mesh objects, the object's vertex count, and the names of its point
attributes.
"""

import math
import sys

import bpy
import numpy as np


def main(argv):
    path, out, *times = argv
    times = [float(t) for t in times]
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    if path.endswith(".glb"):
        bpy.ops.import_scene.gltf(filepath=path)
        # the importer places key t at frame t * fps * fps_base
        frames = [t * scene.render.fps * scene.render.fps_base for t in times]
    else:
        bpy.ops.wm.usd_import(filepath=path)
        frames = times
    meshes = [ob for ob in scene.objects if ob.type == "MESH"]
    ob = meshes[0]
    worlds = []
    for x in frames:
        whole = math.floor(x)
        scene.frame_set(whole, subframe=x - whole)
        depsgraph = bpy.context.evaluated_depsgraph_get()
        ob_eval = ob.evaluated_get(depsgraph)
        me = ob_eval.to_mesh()
        co = np.empty(3 * len(me.vertices), np.float32)
        me.vertices.foreach_get("co", co)
        M = np.array(ob_eval.matrix_world, dtype=np.float64)
        worlds.append(co.reshape(-1, 3).astype(np.float64) @ M[:3, :3].T + M[:3, 3])
        ob_eval.to_mesh_clear()
    np.savez(out, world=np.array(worlds), mesh_objects=len(meshes),
             vertices=len(ob.data.vertices),
             attributes=np.array([a.name for a in ob.data.attributes if a.domain == "POINT"]))


if __name__ == "__main__":
    main(sys.argv[1:])
