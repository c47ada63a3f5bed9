"""Runs inside `blender -b` (make test): the add-on registers, finds the
seqmorph module and unregisters cleanly."""
import pathlib
import sys

import bpy
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

import addon  # noqa: E402


@pytest.fixture
def registered():
    addon.register()
    yield
    addon.unregister()


def test_panel_registers_in_the_morph_tab(registered):
    panel = bpy.types.VIEW3D_PT_seqmorph
    assert panel.bl_category == "Morph" and panel.bl_space_type == "VIEW_3D"


def test_seqmorph_loads_inside_blender():
    ok, version = addon.ui.seqmorph_status()
    assert ok, version
    import seqmorph
    assert version == seqmorph.__version__
    weights = seqmorph.mvc_weights([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
                                   [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], [[0.1, 0.2, 0.3]])
    assert weights.shape == (1, 4) and abs(weights.sum() - 1) < 1e-12


def test_unregister_removes_the_panel():
    addon.register()
    addon.unregister()
    assert not hasattr(bpy.types, "VIEW3D_PT_seqmorph")
