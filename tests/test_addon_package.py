"""make addon's packages: the legacy zip loads in Blender with its own
seqmorph and libraries (no PYTHONPATH, no repository on the path), and the
extension zip holds a manifest and a well-formed wheel. Skipped without
Blender or patchelf."""
import os
import pathlib
import re
import shutil
import subprocess
import sys
import zipfile

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.skipif(shutil.which("blender") is None or shutil.which("patchelf") is None,
                                reason="Blender or patchelf is absent")


@pytest.fixture(scope="module")
def packages(tmp_path_factory):
    out = tmp_path_factory.mktemp("dist")
    subprocess.run([sys.executable, str(REPO / "scripts" / "package_addon.py"), "--out", str(out)],
                   check=True, capture_output=True)
    return out


def test_the_legacy_add_on_loads_its_own_seqmorph(packages, tmp_path):
    (legacy,) = packages.glob("seqmorph-addon-*.zip")
    addons = tmp_path / "scripts" / "addons"
    addons.mkdir(parents=True)
    zipfile.ZipFile(legacy).extractall(addons)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["BLENDER_USER_SCRIPTS"] = str(tmp_path / "scripts")
    check = ("import bpy, seqmorph\n"
             "print('SEQMORPH', seqmorph.__file__)\n"
             "w = seqmorph.mvc_weights([[0,0,0],[1,0,0],[0,1,0],[0,0,1]],"
             " [[0,2,1],[0,1,3],[0,3,2],[1,2,3]], [[0.1,0.2,0.3]])\n"
             "assert abs(w.sum() - 1) < 1e-12\n"
             "assert hasattr(bpy.types, 'SEQMORPH_OT_morph')\n")
    run = subprocess.run(["blender", "-b", "--factory-startup", "--addons", "seqmorph_morph",
                          "--python-exit-code", "1", "--python-expr", check],
                         cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert f"SEQMORPH {addons / 'seqmorph_morph' / 'vendor' / 'seqmorph'}" in run.stdout


def test_the_extension_has_a_manifest_and_a_wheel(packages):
    (extension,) = packages.glob("seqmorph-extension-*.zip")
    archive = zipfile.ZipFile(extension)
    manifest = archive.read("blender_manifest.toml").decode()
    for field in ('schema_version = "1.0.0"', 'id = "seqmorph"', 'type = "add-on"',
                  'blender_version_min = "4.2.0"', 'platforms = ["linux-x64"]'):
        assert field in manifest
    (wheel_name,) = [n for n in archive.namelist() if n.endswith(".whl")]
    assert f'wheels = ["./{wheel_name}"]' in manifest
    assert wheel_name.endswith("-cp311-abi3-linux_x86_64.whl")
    wheel = zipfile.ZipFile(__import__("io").BytesIO(archive.read(wheel_name)))
    names = set(wheel.namelist())
    assert {"seqmorph/__init__.py", "seqmorph/_core.abi3.so"} <= names
    assert any(n.startswith("seqmorph/.libs/libcholmod") for n in names)
    record = [n for n in names if n.endswith("dist-info/RECORD")]
    listed = {line.split(",")[0] for line in wheel.read(record[0]).decode().splitlines()}
    assert listed == names


def test_meson_installs_every_file_of_the_package():
    # The add-on's packaging copies the files meson.build lists: one left
    # out would be missing from both installs.
    listed = set(re.findall(r"'(seqmorph/[\w/]+\.py)'", (REPO / "meson.build").read_text()))
    present = {str(p.relative_to(REPO)) for p in (REPO / "seqmorph").rglob("*.py")}
    assert listed == present
