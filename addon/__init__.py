# SPDX-License-Identifier: GPL-3.0-or-later
"""seqmorph for Blender: morph one animated object into another.

The add-on only maps Blender data to seqmorph (numpy arrays in and out);
every geometry algorithm lives in the seqmorph package. For now it shows,
in the 3D view's sidebar (tab "Morph"), whether seqmorph loads in this
Blender and which version it is.
"""

bl_info = {
    "name": "seqmorph",
    "author": "seqmorph developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D Viewport > Sidebar > Morph",
    "description": "Mesh sequence morphing: transfer, blend and interpolate animated meshes",
    "category": "Animation",
}

if "bpy" in locals():
    import importlib

    importlib.reload(ui)  # noqa: F821
else:
    from . import ui

import bpy  # noqa: E402,F401

classes = ui.classes


def register():
    for cls in classes:
        bpy.utils.register_class(cls)


def unregister():
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
