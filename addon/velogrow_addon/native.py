"""Finds and loads velogrow (the native core) without ever raising.

The built zip bundles the package as ``<addon>/velogrow`` (with _core and the
OpenMesh libraries next to it); a development checkout falls back to a
``velogrow`` importable from sys.path. The outcome is kept so the
preferences can show the version and origin, or what went wrong.
"""

import importlib
import os
import sys

vg = None  #: the velogrow module, or None if it could not load
origin = ""  #: the file it loaded from
error = ""  #: why it could not load (a message for the user)


def load():
    global vg, origin, error
    if vg is not None:
        return vg
    tried = []
    for name in (__package__ + ".velogrow", "velogrow"):
        try:
            mod = importlib.import_module(name)
        except ImportError as exc:
            tried.append(f"{name}: {exc}")
            continue
        vg, origin, error = mod, os.path.dirname(mod.__file__), ""
        return vg
    py = "%d.%d" % sys.version_info[:2]
    hint = ("velogrow's native module is built for Python 3.11; this Blender runs Python "
            f"{py}." if py != "3.11" else
            "Reinstall the add-on zip built by `./dev addon` for this platform.")
    error = "velogrow could not be loaded. " + hint + " Details: " + "; ".join(tried)
    return None


def version() -> str:
    return getattr(vg, "__version__", "") if vg is not None else ""
