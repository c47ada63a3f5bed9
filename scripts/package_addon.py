"""make addon: the Blender add-on as an installable zip for Blender 3.4+
(a legacy add-on with bl_info, seqmorph and its compiled module inside) and
as an extension for Blender 4.2+ (blender_manifest.toml, seqmorph as a
bundled linux-x64 wheel).

    /usr/bin/python3 scripts/package_addon.py [--out dist]

The compiled module needs CHOLMOD, KLU, UMFPACK, OpenBLAS and OpenMP; their
shared libraries are copied beside it (into .libs, found through an
$ORIGIN run path set with patchelf), so the add-on loads on a machine
without them. glibc and libgcc_s, present everywhere, are not copied.
"""
from __future__ import annotations

import argparse
import base64
import hashlib
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile

REPO = pathlib.Path(__file__).resolve().parents[1]
ADDON_NAME = "seqmorph_morph"  # not "seqmorph": the add-on imports the library of that name
SYSTEM = re.compile(r"^(linux-vdso|libc\.|libm\.|libdl\.|libpthread\.|librt\.|ld-linux|"
                    r"libgcc_s\.)")
MANIFEST = """schema_version = "1.0.0"
id = "seqmorph"
version = "{version}"
name = "seqmorph"
tagline = "Morph one animated mesh into another"
maintainer = "seqmorph developers"
type = "add-on"
blender_version_min = "4.2.0"
license = ["SPDX:GPL-3.0-or-later"]
platforms = ["linux-x64"]
wheels = ["./wheels/{wheel}"]

[permissions]
files = "Reads rig files and writes the morph's point cache beside the .blend"
"""


def version() -> str:
    text = (REPO / "seqmorph" / "__init__.py").read_text()
    return re.search(r'__version__ = "([^"]+)"', text).group(1)


def package_files() -> list[str]:
    """The seqmorph package's Python files, as meson.build installs them."""
    text = (REPO / "meson.build").read_text()
    return re.findall(r"'(seqmorph/[\w/]+\.py)'", text)


def shared_libraries(module: pathlib.Path) -> list[pathlib.Path]:
    """The non-system shared libraries `module` loads, with ldd."""
    listing = subprocess.run(["ldd", str(module)], capture_output=True, text=True,
                             check=True).stdout
    found = []
    for line in listing.splitlines():
        match = re.match(r"\s*(\S+) => (\S+)", line)
        if match and not SYSTEM.match(match.group(1)):
            found.append(pathlib.Path(match.group(2)).resolve())
    return found


def stage_library(into: pathlib.Path) -> None:
    """seqmorph's Python files, its compiled module and the libraries it
    needs, under `into`/seqmorph."""
    for relative in package_files():
        target = into / relative
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO / relative, target)
    module = (REPO / "seqmorph" / "_core.abi3.so").resolve()
    if not module.exists():
        raise SystemExit("package_addon.py: build first (make build)")
    copied = into / "seqmorph" / "_core.abi3.so"
    shutil.copy2(module, copied)
    libs = into / "seqmorph" / ".libs"
    libs.mkdir()
    for library in shared_libraries(module):
        name = subprocess.run(["patchelf", "--print-soname", str(library)], capture_output=True,
                              text=True, check=True).stdout.strip() or library.name
        shutil.copy2(library, libs / name)
        subprocess.run(["patchelf", "--set-rpath", "$ORIGIN", str(libs / name)], check=True)
    subprocess.run(["patchelf", "--set-rpath", "$ORIGIN/.libs", str(copied)], check=True)


def stage_addon(into: pathlib.Path) -> None:
    into.mkdir(parents=True)
    for source in sorted((REPO / "addon").glob("*.py")):
        shutil.copy2(source, into / source.name)


def zip_tree(root: pathlib.Path, out: pathlib.Path) -> None:
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as archive:
        for path in sorted(root.rglob("*")):
            if path.is_file():
                archive.write(path, path.relative_to(root))


def wheel(staged: pathlib.Path, out_dir: pathlib.Path, ver: str) -> pathlib.Path:
    """A wheel of the staged library (abi3: one wheel for every CPython 3.11+)."""
    name = f"seqmorph-{ver}-cp311-abi3-linux_x86_64.whl"
    info = f"seqmorph-{ver}.dist-info"
    files = {f"{info}/METADATA": f"Metadata-Version: 2.1\nName: seqmorph\nVersion: {ver}\n"
                                 "Requires-Dist: numpy\n",
             f"{info}/WHEEL": "Wheel-Version: 1.0\nGenerator: seqmorph package_addon.py\n"
                              "Root-Is-Purelib: false\nTag: cp311-abi3-linux_x86_64\n"}
    records = []
    out = out_dir / name
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as archive:
        for path in sorted(staged.rglob("*")):
            if path.is_file():
                data = path.read_bytes()
                arcname = str(path.relative_to(staged))
                archive.writestr(arcname, data)
                digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=")
                records.append(f"{arcname},sha256={digest.decode()},{len(data)}")
        for arcname, text in files.items():
            data = text.encode()
            archive.writestr(arcname, data)
            digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=")
            records.append(f"{arcname},sha256={digest.decode()},{len(data)}")
        records.append(f"{info}/RECORD,,")
        archive.writestr(f"{info}/RECORD", "\n".join(records) + "\n")
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(REPO / "dist"))
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    ver = version()
    with tempfile.TemporaryDirectory(prefix="seqmorph-package-") as tmp:
        tmp = pathlib.Path(tmp)
        legacy = tmp / "legacy" / ADDON_NAME
        stage_addon(legacy)
        stage_library(legacy / "vendor")
        legacy_zip = out / f"seqmorph-addon-{ver}.zip"
        zip_tree(tmp / "legacy", legacy_zip)

        library = tmp / "library"
        stage_library(library)
        extension = tmp / "extension"
        stage_addon(extension)
        (extension / "wheels").mkdir()
        built = wheel(library, extension / "wheels", ver)
        (extension / "blender_manifest.toml").write_text(MANIFEST.format(version=ver,
                                                                          wheel=built.name))
        extension_zip = out / f"seqmorph-extension-{ver}.zip"
        zip_tree(extension, extension_zip)
    print(f"wrote {legacy_zip} (Blender 3.4+: Preferences > Add-ons > Install)")
    print(f"wrote {extension_zip} (Blender 4.2+: Preferences > Get Extensions > "
          "Install from Disk)")


if __name__ == "__main__":
    sys.exit(main())
