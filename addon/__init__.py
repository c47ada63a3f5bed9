# SPDX-License-Identifier: GPL-3.0-or-later
"""seqmorph for Blender: morph one animated object into another.

The add-on only maps Blender data to seqmorph (numpy arrays in and out);
every geometry algorithm lives in the seqmorph package. The 3D view's
sidebar (tab "Morph", ui.py) holds the scene's settings (properties.py) and
the operators (operators.py: morph, fill the bone map, show markers);
skeletons.py makes the two rigs from armatures, vertex groups or rig files;
live.py morphs again when a weight changes; helpers.py reads and writes
the rest of the Blender data.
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

import os  # noqa: E402
import sys  # noqa: E402

# The packaged add-on (make addon) carries its own seqmorph in vendor/.
_VENDOR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "vendor")
if os.path.isdir(_VENDOR) and _VENDOR not in sys.path:
    sys.path.insert(0, _VENDOR)

if "bpy" in locals():
    import importlib

    for module in (helpers, skeletons, live, properties, operators, ui):  # noqa: F821
        importlib.reload(module)
else:
    from . import helpers, live, operators, properties, skeletons, ui

import bpy  # noqa: E402

classes = properties.classes + operators.classes + ui.classes


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.seqmorph = bpy.props.PointerProperty(type=properties.SeqmorphSettings)
    live.register()


def unregister():
    live.unregister()
    del bpy.types.Scene.seqmorph
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
