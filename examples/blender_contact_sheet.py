"""Runs inside `blender -b`: lays out the meshes of a contact-sheet spec
(written by examples/render.py) in a grid, labels rows and columns, and
renders one PNG with the Workbench engine and an orthographic camera; with
`frame_count` in the spec (each layer's vertices then (frames, n, 3)), one
PNG per frame, numbered into the `####` of its output path."""
import json
import sys

import bpy
import numpy as np

PALETTE = [(0.85, 0.55, 0.35), (0.40, 0.60, 0.85), (0.55, 0.78, 0.45), (0.80, 0.45, 0.70),
           (0.85, 0.75, 0.35), (0.55, 0.55, 0.60)]


def material(name, color):
    mat = bpy.data.materials.new(name)
    mat.diffuse_color = (*color, 1.0)
    return mat


def add_mesh(name, vertices, faces, location, mat):
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(vertices))
    mesh.vertices.foreach_set("co", vertices.astype(np.float32).ravel())
    mesh.loops.add(3 * len(faces))
    mesh.loops.foreach_set("vertex_index", faces.astype(np.int32).ravel())
    mesh.polygons.add(len(faces))
    mesh.polygons.foreach_set("loop_start", np.arange(0, 3 * len(faces), 3, dtype=np.int32))
    mesh.polygons.foreach_set("loop_total", np.full(len(faces), 3, dtype=np.int32))
    mesh.update()
    mesh.validate()
    mesh.materials.append(mat)
    obj = bpy.data.objects.new(name, mesh)
    obj.location = location
    bpy.context.scene.collection.objects.link(obj)
    return obj


def add_label(text, location, size, mat):
    curve = bpy.data.curves.new(f"label {text}", "FONT")
    curve.body = text
    curve.size = size
    curve.align_x = "CENTER"
    curve.align_y = "CENTER"
    obj = bpy.data.objects.new(f"label {text}", curve)
    obj.location = location
    obj.rotation_euler = (np.pi / 2, 0, 0)  # face the camera, which looks along +y
    obj.data.materials.append(mat)
    bpy.context.scene.collection.objects.link(obj)


def main():
    spec = json.load(open(sys.argv[sys.argv.index("--") + 1]))
    data = np.load(spec["data"])
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)

    frame_count = spec.get("frame_count")
    cells = {(r, c): [(data["v_" + layer["key"]].reshape(frame_count or 1, -1, 3),
                       data["f_" + layer["key"]], layer["color"])
                      for layer in cell]
             for r, row in enumerate(spec["rows"]) for c, cell in enumerate(row["cells"])}
    extent = np.max([np.vstack([v.reshape(-1, 3) for v, _, _ in layers]).max(0) -
                     np.vstack([v.reshape(-1, 3) for v, _, _ in layers]).min(0)
                     for layers in cells.values()], axis=0)
    cell_w, cell_h = extent[0] * 1.15, extent[2] * 1.15
    if not any(row["label"] for row in spec["rows"]):
        label_w = 0.0
    else:
        label_w = 0.9 * cell_w if cell_w < 2 * cell_h else 0.45 * cell_w
    header_h = 0.25 * cell_h if spec["column_labels"] else 0.0
    rows = len(spec["rows"])
    cols = max(len(row["cells"]) for row in spec["rows"])
    text_size = 0.12 * min(cell_w, cell_h) + 0.06 * cell_h
    ink = material("ink", (0.1, 0.1, 0.1))

    meshes = []
    for r, row in enumerate(spec["rows"]):
        row_mat = material(f"row {r}", PALETTE[r % len(PALETTE)])
        z = -(r + 0.5) * cell_h
        if row["label"]:
            add_label(row["label"], (label_w / 2, 0, z), text_size, ink)
        for c in range(len(row["cells"])):
            for k, (v, f, color) in enumerate(cells[(r, c)]):
                mat = row_mat if color is None else material(f"layer {r} {c} {k}", color)
                obj = add_mesh(f"mesh {r} {c} {k}", v[0], f,
                               (label_w + (c + 0.5) * cell_w, 0, z), mat)
                meshes.append((obj.data, v))
    for c, text in enumerate(spec["column_labels"]):
        add_label(text, (label_w + (c + 0.5) * cell_w, 0, header_h / 2), text_size, ink)

    total_w = label_w + cols * cell_w
    total_h = header_h + rows * cell_h
    scene = bpy.context.scene
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    camera.data.type = "ORTHO"
    camera.data.sensor_fit = "HORIZONTAL"
    camera.data.ortho_scale = total_w
    camera.data.clip_end = 10 * (extent[1] + total_w)
    camera.location = (total_w / 2, -5 * (extent[1] + 1), header_h - total_h / 2)
    camera.rotation_euler = (np.pi / 2, 0, 0)
    scene.collection.objects.link(camera)
    scene.camera = camera

    scene.render.engine = "BLENDER_WORKBENCH"
    scene.display.shading.light = "STUDIO"
    scene.display.shading.color_type = "MATERIAL"
    scene.display.shading.show_cavity = True
    if spec["xray"] is not None:
        scene.display.shading.show_xray = True
        scene.display.shading.xray_alpha = spec["xray"]
    scene.render.film_transparent = False
    scene.world = bpy.data.worlds.new("world") if scene.world is None else scene.world
    scene.world.color = (1.0, 1.0, 1.0)
    scene.display.shading.background_type = "WORLD"
    pixels = spec["cell_pixels"]
    scene.render.resolution_x = int(pixels * total_w / cell_w)
    scene.render.resolution_y = int(scene.render.resolution_x * total_h / total_w)
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    for t in range(frame_count or 1):
        for mesh, frames in meshes:
            mesh.vertices.foreach_set("co", frames[t].astype(np.float32).ravel())
            mesh.update()
        scene.render.filepath = spec["out"].replace("####", f"{t:04d}")
        bpy.ops.render.render(write_still=True)


main()
