"""A screenshot of the Morph panel in a real Blender window (for docs/).

    xvfb-run -a -s "-screen 0 1600x1000x24" blender --factory-startup \\
        --python examples/blender_panel_screenshot.py -- SCENE.blend OUT.png

OUT "-" leaves the window open for a screenshot taken from outside (under
Xvfb, Blender 5's own screenshot reads back a black buffer):
scripts/panel-screenshot does that with xwd.

SCENE.blend is, say, what examples/blender_synthetic_scene.py makes.
Blender 3.4 has no Python API to pick a sidebar tab, so the other 3D-view
sidebar panels are unregistered in this session, and no object is left
active (the Item tab's own Transform panel cannot be unregistered), so the
Morph tab is the one shown.
"""
import pathlib
import sys

import bpy

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

import addon  # noqa: E402

SCENE, OUT = sys.argv[sys.argv.index("--") + 1:][:2]


def only_the_morph_tab() -> None:
    for cls in list(bpy.types.Panel.__subclasses__()):
        if (getattr(cls, "bl_space_type", "") == "VIEW_3D" and
                getattr(cls, "bl_region_type", "") == "UI" and
                getattr(cls, "bl_category", "") in ("Tool", "View", "Item", "Animation")):
            try:
                bpy.utils.unregister_class(cls)
            except RuntimeError:  # a panel Blender keeps
                pass


def show_the_sidebar():
    for area in bpy.context.window.screen.areas:
        if area.type == "VIEW_3D":
            area.spaces.active.show_region_ui = True
            region = next(r for r in area.regions if r.type == "WINDOW")
            with bpy.context.temp_override(area=area, region=region):
                bpy.ops.view3d.view_axis(type="FRONT")
                bpy.ops.view3d.view_all()


def shoot():
    with bpy.context.temp_override(window=bpy.context.window_manager.windows[0]):
        # drawn now: under Xvfb newer Blenders read back an undrawn (black) buffer otherwise
        bpy.ops.wm.redraw_timer(type="DRAW_WIN_SWAP", iterations=1)
        bpy.ops.screen.screenshot(filepath=str(pathlib.Path(OUT).resolve()))
    bpy.ops.wm.quit_blender()


addon.register()
bpy.ops.wm.open_mainfile(filepath=str(pathlib.Path(SCENE).resolve()))
only_the_morph_tab()
bpy.context.view_layer.objects.active = None
bpy.app.timers.register(show_the_sidebar, first_interval=1.0)
if OUT != "-":
    bpy.app.timers.register(shoot, first_interval=4.0)
