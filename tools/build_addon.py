"""Builds dist/velogrow-<version>.zip: one archive that Blender 3.4+ installs
as a legacy add-on (bl_info) and Blender 4.2+ as an extension
(blender_manifest.toml), with the native module and the OpenMesh libraries
it links inside.

    python tools/build_addon.py [--out dist]

Run by `./dev addon` after the native build. The zip holds one folder,
velogrow_addon/, with the add-on's modules, blender_manifest.toml and the
velogrow package (python/velogrow with _core*.so and libOpenMesh*.so).
"""

import argparse
import glob
import os
import re
import shutil
import subprocess
import sys
import zipfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ADDON = os.path.join(ROOT, "addon", "velogrow_addon")
PKG = os.path.join(ROOT, "python", "velogrow")


def project_version():
    text = open(os.path.join(ROOT, "pyproject.toml"), encoding="utf-8").read()
    return re.search(r'^version\s*=\s*"([^"]+)"', text, re.M).group(1)


def bundled_libraries(module):
    """The OpenMesh shared libraries the module links (found with ldd)."""
    out = subprocess.run(["ldd", module], capture_output=True, text=True, check=True).stdout
    libs = []
    for line in out.splitlines():
        m = re.match(r"\s*(libOpenMesh\S+)\s+=>\s+(\S+)", line)
        if m:
            if m.group(2) == "not":
                sys.exit(f"{module} links {m.group(1)}, which is not installed")
            libs.append((m.group(1), m.group(2)))
    return libs


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "dist"))
    args = ap.parse_args()
    version = project_version()
    modules = glob.glob(os.path.join(PKG, "_core*.so"))
    if len(modules) != 1:
        sys.exit(f"expected one built velogrow/_core*.so in {PKG}, found {modules}; "
                 "run ./dev build")
    module = modules[0]
    runpath = subprocess.run(["readelf", "-d", module], capture_output=True, text=True).stdout
    if "$ORIGIN" not in runpath:
        sys.exit(f"{module} has no $ORIGIN run path; rebuild with ./dev build")
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, f"velogrow-{version}.zip")
    tmp = path + ".tmp"
    top = "velogrow_addon"
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for f in sorted(os.listdir(ADDON)):
            src = os.path.join(ADDON, f)
            if f == "__init__.py":
                text = open(src, encoding="utf-8").read()
                tup = ", ".join(str(int(x)) for x in version.split(".")[:3])
                text = re.sub(r'"version": \([^)]*\)', f'"version": ({tup})', text)
                z.writestr(f"{top}/{f}", text)
            elif f.endswith(".py"):
                z.write(src, f"{top}/{f}")
            elif f == "blender_manifest.toml":
                text = open(src, encoding="utf-8").read()
                text = re.sub(r'^version = "[^"]*"', f'version = "{version}"', text, flags=re.M)
                z.writestr(f"{top}/{f}", text)
        for dirpath, dirnames, files in os.walk(PKG):
            dirnames[:] = sorted(d for d in dirnames if d != "__pycache__")
            rel = os.path.relpath(dirpath, PKG)
            for f in sorted(files):
                if f.endswith(".py"):
                    arc = os.path.normpath(os.path.join(top, "velogrow", rel, f))
                    z.write(os.path.join(dirpath, f), arc)
        z.write(module, f"{top}/velogrow/{os.path.basename(module)}")
        for name, lib in bundled_libraries(module):
            z.write(lib, f"{top}/velogrow/{name}")
    os.replace(tmp, path)
    print(path)


if __name__ == "__main__":
    main()
