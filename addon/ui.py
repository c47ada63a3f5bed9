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
        ok, text = seqmorph_status()
        if ok:
            self.layout.label(text=f"seqmorph {text}", icon="CHECKMARK")
        else:
            self.layout.label(text="seqmorph does not load:", icon="ERROR")
            self.layout.label(text=text)


classes = (VIEW3D_PT_seqmorph,)
