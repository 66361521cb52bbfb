"""The thesis' model library (chapter 7) as parameterized recipes.

    import velogrow.recipes as recipes
    recipes.list()                       # names
    recipes.describe("tomato")           # parameters, defaults, ranges, variants
    s = recipes.build("tomato", seed=3, sigma=0.5)
    s = recipes.build("tomato", **recipes.variants("tomato")["fig7.12-upper"])

A recipe is a sequence of stages (operators, then a duration in seconds) or
Petri nets. Times follow the thesis (dt = 0.1 s a step); the seed picks the
random placements and jitters (a bump's angle, a thorn's site), so two seeds
give two variants of the same model and one seed always the same surface.
``build(..., progress=callback)`` calls ``callback(surface)`` after every
step; an exception raised by the callback aborts the build.

Families: :mod:`.fruit` (7.1, 7.2.1), :mod:`.deformed` (7.2.2, 7.4.2-7.4.3),
:mod:`.branching` (7.3), :mod:`.mushrooms` (7.4.1, 7.4.5),
:mod:`.architecture` (7.4.4).
"""

from ._base import (  # noqa: F401
    EXPERIMENTAL,
    RECIPES,
    Grower,
    Param,
    Recipe,
    build,
    defaults,
    describe,
    list,
    validate,
    variants,
)
from . import fruit, deformed, branching, mushrooms, architecture  # noqa: E402,F401  (register)
from .branching import branch_net  # noqa: E402,F401

__all__ = ["EXPERIMENTAL", "Param", "RECIPES", "Recipe", "build", "describe", "list",
           "validate", "variants"]
