"""velogrow: grow organic 3D models from velocity-driven Volipoc surfaces.

Importing velogrow never imports bpy; the Blender add-on lives apart.
"""

try:
    from . import _core
except ImportError as exc:  # pragma: no cover - exercised only on a broken install
    raise ImportError(
        "velogrow's native module (velogrow._core) could not be loaded: "
        f"{exc}. Build it with `./dev build` or `pip install .`; it needs "
        "CPython 3.11 on the platform it was built for."
    ) from exc

from ._core import (
    MAX_POINTS,
    CheckReport,
    FileFormatError,
    FileIOError,
    InvalidInputError,
    InvalidTypeError,
    InvariantError,
    Mesh,
    Params,
    PointLimitError,
    StepStats,
    Surface,
    SurfaceParams,
    VelogrowError,
)

from . import _pickle, ops, petri, recipes  # noqa: E402,F401  (need _core loaded)
from .petri import PetriNet  # noqa: E402

__version__ = _core.__version__

__all__ = [
    "MAX_POINTS",
    "CheckReport",
    "FileFormatError",
    "FileIOError",
    "InvalidInputError",
    "InvalidTypeError",
    "InvariantError",
    "Mesh",
    "Params",
    "PointLimitError",
    "StepStats",
    "Surface",
    "SurfaceParams",
    "VelogrowError",
    "__version__",
    "PetriNet",
    "ops",
    "petri",
    "recipes",
]
