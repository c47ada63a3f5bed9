"""Run Blender with the seqmorph add-on of this checkout for one session
(nothing is installed into Blender's preferences):

    blender demo-out/morph.blend --python examples/blender_with_addon.py

The Morph panel is then in the 3D view's sidebar (N), tab "Morph".
"""
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

import addon  # noqa: E402

addon.register()
