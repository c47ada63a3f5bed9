# SPDX-License-Identifier: GPL-3.0-or-later
"""The sidebar panel (3D view, tab "Morph")."""
import bpy


def seqmorph_status() -> tuple[bool, str]:
    """(True, version) when the seqmorph module loads here, else (False, why)."""
    try:
        import seqmorph
    except ImportError as exc:  # the compiled module or a library it needs is missing
        return False, str(exc)
    return True, seqmorph.__version__


class VIEW3D_PT_seqmorph(bpy.types.Panel):
    bl_label = "seqmorph"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Morph"

    def draw(self, context):
        layout = self.layout
        ok, text = seqmorph_status()
        if not ok:
            layout.label(text="seqmorph does not load:", icon="ERROR")
            layout.label(text=text)
            return
        settings = context.scene.seqmorph
        for side in ("source", "target"):
            box = layout.box()
            box.prop(settings, side)
            box.prop(settings, f"{side}_rig", text="Rig")
            row = box.row(align=True)
            row.prop(settings, f"{side}_start", text="Start")
            row.prop(settings, f"{side}_end", text="End")
        layout.prop(settings, "strategy", text="")
        column = layout.column()
        column.prop(settings, "shape_weight")
        column.prop(settings, "motion_weight")
        layout.prop(settings, "bake_shape_keys")
        layout.operator("seqmorph.morph", icon="MOD_MESHDEFORM")
        layout.label(text=f"seqmorph {text}")


classes = (VIEW3D_PT_seqmorph,)
