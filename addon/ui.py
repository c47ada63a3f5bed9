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


class SEQMORPH_UL_bone_map(bpy.types.UIList):
    """The bone map: each source bone and the target bone it pairs with."""

    def draw_item(self, context, layout, _data, item, _icon, _active_data, _active_property,
                  _index=0, _flt_flag=0):
        row = layout.row(align=True)
        row.label(text=item.source_bone, icon="BONE_DATA")
        target = context.scene.seqmorph.target
        armature = target.find_armature() if target is not None else None
        if armature is None:
            row.prop(item, "target_bone", text="")
        else:
            row.prop_search(item, "target_bone", armature.data, "bones", text="")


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
            box.prop(settings, f"{side}_skeleton", text="", icon="ARMATURE_DATA")
            if getattr(settings, f"{side}_skeleton") == "FILE":
                box.prop(settings, f"{side}_rig", text="Rig")
            row = box.row(align=True)
            row.prop(settings, f"{side}_start", text="Start")
            row.prop(settings, f"{side}_end", text="End")
        if settings.source_skeleton == settings.target_skeleton == "ARMATURE":
            box = layout.box()
            row = box.row()
            row.label(text="Bone map")
            row.operator("seqmorph.fill_bone_map", text="Fill", icon="FILE_REFRESH")
            box.template_list("SEQMORPH_UL_bone_map", "", settings, "bone_map", settings,
                              "bone_map_index", rows=4)
            if not len(settings.bone_map):
                box.label(text="Empty: bones pair by name", icon="INFO")
        layout.operator("seqmorph.show_markers", icon="EMPTY_SINGLE_ARROW")
        layout.prop(settings, "strategy", text="")
        column = layout.column()
        column.prop(settings, "shape_weight")
        column.prop(settings, "motion_weight")
        layout.prop(settings, "refine")
        layout.prop(settings, "bake_shape_keys")
        layout.operator("seqmorph.morph", icon="MOD_MESHDEFORM")
        layout.label(text=f"seqmorph {text}")


classes = (SEQMORPH_UL_bone_map, VIEW3D_PT_seqmorph)
