"""Blender as the oracle of tanspace's mesh frames: run by Blender's Python (the ``bpy``
wheel, in its own venv: it pins numpy < 2), never imported by tanspace.

    python blender_oracle.py JOBS.json

JOBS.json is a list of jobs, each a dict:

* ``{"kind": "tangents", "obj": PATH, "out": OUT.npz}``: import the OBJ (file axes
  kept: forward -Z, up Y), its normals set as Blender's float ("free") custom normals
  from the file's ``vn`` (the importer stores them in a 16-bit encoding, up to a few
  hundredths of a degree off), n-gons triangulated (``calc_tangents`` takes only
  triangles and quads), then ``Mesh.calc_tangents()``: MikkTSpace. OUT.npz holds per
  Blender face corner: ``corner`` (the file's face corner it came from, in file order),
  ``tangent``, ``sign``, ``normal``, ``position``, ``uv``; ``face_size``, the corners
  of each of Blender's faces (its corners face after face); and ``import_normal``, the
  importer's own normal of each file corner (before the float normals replace it).
* ``{"kind": "bake", "obj": PATH, "map": PNG, "size": N, "out": OUT.npz}``: Cycles
  (CPU, one sample) bakes the object-space NORMAL pass of the mesh, shaded by a
  Diffuse BSDF whose normal is a Normal Map node (tangent space, the mesh's UV map)
  fed the map (Non-Color, closest texel), into an N x N float image, no margin.
  OUT.npz holds ``rgb`` (N, N, 3), row 0 the top of the image: (n + 1) / 2 in the
  mesh's axes where a triangle covers the texel.

Prints one line per job; exits 1 with a line on the first job that fails.
"""

import json
import sys

import bpy  # isort: skip (first: bmesh is importable once bpy is)
import bmesh  # isort: skip
import numpy as np


def _obj_corner_normals(path):
    """The file's normal of every face corner, in file order (None if a corner has none)."""
    vn, out = [], []
    with open(path) as fh:
        for raw in fh:
            tok = raw.split("#", 1)[0].split()
            if not tok:
                continue
            if tok[0] == "vn":
                vn.append([float(x) for x in tok[1:4]])
            elif tok[0] == "f" and len(tok) >= 4:
                for c in tok[1:]:
                    parts = c.split("/")
                    if len(parts) < 3 or not parts[2]:
                        return None
                    i = int(parts[2])
                    out.append(vn[i - 1 if i > 0 else len(vn) + i])
    n = np.array(out, dtype=np.float64)
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def _import(path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.wm.obj_import(filepath=path, forward_axis="NEGATIVE_Z", up_axis="Y", use_split_objects=False)
    objs = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    if len(objs) != 1:
        raise RuntimeError(f"{path}: {len(objs)} mesh objects after import, expected 1")
    return objs[0]


def _get(coll, attr, width, dtype=np.float32):
    a = np.zeros(len(coll) * width, dtype=dtype)
    coll.foreach_get(attr, a)
    return a.reshape(len(coll), width) if width > 1 else a


def _free_normals(me, normals):
    """Replace the importer's encoded custom normals by float ones (Blender 4.5+)."""
    if "custom_normal" in me.attributes:
        me.attributes.remove(me.attributes["custom_normal"])
    attr = me.attributes.new("custom_normal", "FLOAT_VECTOR", "CORNER")
    attr.data.foreach_set("vector", normals.astype(np.float32).ravel())
    me.update()


def tangents(job):
    obj = _import(job["obj"])
    me = obj.data
    n_loops = len(me.loops)
    import_normal = _get(me.loops, "normal", 3)
    file_normals = _obj_corner_normals(job["obj"])
    if file_normals is None or len(file_normals) != n_loops:
        raise RuntimeError(
            f"{job['obj']}: Blender made {n_loops} face corners, the file has "
            f"{None if file_normals is None else len(file_normals)} with normals"
        )
    _free_normals(me, file_normals)
    orig = me.attributes.new("tanspace_corner", "INT", "CORNER")
    orig.data.foreach_set("value", np.arange(n_loops, dtype=np.int32))
    if any(p.loop_total > 4 for p in me.polygons):
        bm = bmesh.new()
        bm.from_mesh(me)
        bmesh.ops.triangulate(bm, faces=[f for f in bm.faces if len(f.verts) > 4], ngon_method="BEAUTY")
        bm.to_mesh(me)
        bm.free()
        me.update()
    me.calc_tangents()
    start = _get(me.polygons, "loop_start", 1, np.int32)
    size = _get(me.polygons, "loop_total", 1, np.int32)
    if not np.array_equal(start, np.cumsum(size) - size):
        raise RuntimeError("Blender's face corners are not face after face")
    corner = _get(me.attributes["tanspace_corner"].data, "value", 1, np.int32)
    vert = _get(me.loops, "vertex_index", 1, np.int32)
    co = _get(me.vertices, "co", 3)
    np.savez(
        job["out"],
        corner=corner,
        tangent=_get(me.loops, "tangent", 3),
        sign=_get(me.loops, "bitangent_sign", 1),
        normal=_get(me.loops, "normal", 3),
        position=co[vert],
        uv=_get(me.uv_layers.active.data, "uv", 2),
        import_normal=import_normal,
        face_size=size,
    )
    return f"{len(me.polygons)} faces, {len(me.loops)} corners"


def bake(job):
    obj = _import(job["obj"])
    me = obj.data
    file_normals = _obj_corner_normals(job["obj"])
    if file_normals is not None and len(file_normals) == len(me.loops):
        _free_normals(me, file_normals)
    size = int(job["size"])
    target = bpy.data.images.new("tanspace_bake", size, size, float_buffer=True)
    target.colorspace_settings.name = "Non-Color"
    nmap = bpy.data.images.load(job["map"])
    nmap.colorspace_settings.name = "Non-Color"
    mat = bpy.data.materials.new("tanspace_bake")
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    tex = nodes.new("ShaderNodeTexImage")
    tex.image, tex.interpolation = nmap, "Closest"
    nm = nodes.new("ShaderNodeNormalMap")
    nm.space, nm.uv_map = "TANGENT", me.uv_layers.active.name
    bsdf = nodes.new("ShaderNodeBsdfDiffuse")
    out = nodes.new("ShaderNodeOutputMaterial")
    links.new(tex.outputs["Color"], nm.inputs["Color"])
    links.new(nm.outputs["Normal"], bsdf.inputs["Normal"])
    links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    dest = nodes.new("ShaderNodeTexImage")
    dest.image = target
    nodes.active = dest
    me.materials.clear()
    me.materials.append(mat)
    for p in me.polygons:
        p.material_index = 0
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 1
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    bpy.ops.object.bake(
        type="NORMAL",
        normal_space="OBJECT",
        normal_r="POS_X",
        normal_g="POS_Y",
        normal_b="POS_Z",
        margin=0,
        use_clear=True,
    )
    px = np.array(target.pixels[:], dtype=np.float32).reshape(size, size, 4)[::-1, :, :3]
    np.savez(job["out"], rgb=px)
    return f"{size}x{size} baked"


def main():
    jobs = json.loads(open(sys.argv[1]).read())
    for job in jobs:
        try:
            said = {"tangents": tangents, "bake": bake}[job["kind"]](job)
        except Exception as exc:  # one line: the caller shows it
            print(f"blender_oracle: {job.get('kind')} {job.get('obj')}: {type(exc).__name__}: {exc}", flush=True)
            sys.exit(1)
        print(f"blender_oracle: {job['kind']} {job['obj']}: {said} -> {job['out']}", flush=True)


if __name__ == "__main__":
    main()
