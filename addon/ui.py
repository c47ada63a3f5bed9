# SPDX-License-Identifier: GPL-3.0-or-later
"""The sidebar panel (3D view, tab "Morph")."""
import bpy

from . import helpers


def seqmorph_status() -> tuple[bool, str]:
    """(True, version) when the seqmorph module loads here, else (False, why)."""
    try:
        import seqmorph
    except ImportError as exc:  # the compiled module or a library it needs is missing
        return False, str(exc)
    return True, seqmorph.__version__


FOUND_ICONS = {"NAME": "SORTALPHA", "STRUCTURE": "OUTLINER_DATA_ARMATURE", "LEFT_OUT": "X",
               "USER": "GREASEPENCIL"}


class SEQMORPH_UL_bone_map(bpy.types.UIList):
    """The bone map: each source bone, the target bone it pairs with, and
    how the pair was found (the icon); the selected pair is edited below
    the list, so the rows have the width to show whole names."""

    def draw_item(self, _context, layout, _data, item, _icon, _active_data, _active_property,
                  _index=0, _flt_flag=0):
        split = layout.split(factor=0.5)
        split.label(text=item.source_bone, icon=FOUND_ICONS.get(item.found, "BONE_DATA"))
        split.label(text=item.target_bone or "(left out)")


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
                              "bone_map_index", rows=8)
            if not len(settings.bone_map):
                box.label(text="Empty: bones pair as Fill would", icon="INFO")
            else:
                self.draw_selected_pair(box, settings)
        layout.operator("seqmorph.show_markers", icon="EMPTY_SINGLE_ARROW")
        shown = [o.name for o in (settings.source, settings.target) if o is not None and any(
            c.get(helpers.MARKERS_MARK) == o.name for c in bpy.data.collections)]
        if shown:
            column = layout.column(align=True)
            column.label(text=f"Morph uses the marker empties of {' and '.join(shown)}:",
                         icon="INFO")
            column.label(text="vertex-parent one elsewhere to move its marker,")
            column.label(text="delete its collection to go back")
        layout.prop(settings, "strategy", text="")
        column = layout.column()
        column.prop(settings, "shape_weight")
        column.prop(settings, "motion_weight")
        layout.prop(settings, "refine")
        layout.prop(settings, "bake_shape_keys")
        row = layout.row(align=True)
        row.operator("seqmorph.morph", icon="MOD_MESHDEFORM")
        row.prop(settings, "live", toggle=True, icon="PLAY")
        layout.label(text=f"seqmorph {text}")

    @staticmethod
    def draw_selected_pair(box, settings) -> None:
        paired = sum(1 for p in settings.bone_map if p.target_bone)
        box.label(text=f"{paired} of {len(settings.bone_map)} bones paired")
        if not 0 <= settings.bone_map_index < len(settings.bone_map):
            return
        item = settings.bone_map[settings.bone_map_index]
        row = box.row(align=True)
        row.label(text=f"{item.source_bone}:", icon=FOUND_ICONS.get(item.found, "BONE_DATA"))
        armature = settings.target.find_armature() if settings.target is not None else None
        if armature is None:
            row.prop(item, "target_bone", text="")
        else:
            row.prop_search(item, "target_bone", armature.data, "bones", text="")
        found = item.bl_rna.properties["found"].enum_items[item.found].name
        box.label(text=f"Found: {found.lower()}")


classes = (SEQMORPH_UL_bone_map, VIEW3D_PT_seqmorph)
