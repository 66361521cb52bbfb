"""Pickling of the native types.

A Surface goes through the validated binary file format: pickle stores the
bytes and finds this module's loader by name. A Mesh and a Params go through
their validated pickle state, rebuilt by a loader here too, so a pickle holds
a call that builds the object whole. Pickle's default for a native object
made it in two steps, an empty instance and then its state: a pickle cut
between them loaded an empty instance that crashed the interpreter when used,
and protocols 0 and 1 aborted it while pickling. Types that hold no state
worth pickling refuse with a TypeError at every protocol."""

from ._core import CheckReport, Mesh, Params, StepStats, Surface, _PetriNet


def _surface_from_bytes(data: bytes) -> Surface:
    return Surface.from_bytes(data)


def _reduce_surface(s: Surface):
    return (_surface_from_bytes, (s.to_bytes(),))


def _from_state(cls, state):
    """A cls rebuilt from its pickle state (which validates it, raising the
    reason when it is damaged)."""
    if cls not in (Mesh, Params):
        raise TypeError(f"cannot unpickle a {getattr(cls, '__name__', cls)!r} as a velogrow "
                        "Mesh or Params")
    obj = cls.__new__(cls)
    obj.__setstate__(state)
    return obj


def _reduce_state(obj):
    # A subclass of Params pickles as a Params (the loader builds only the two types).
    return (_from_state, (type(obj) if type(obj) is Mesh else Params, obj.__getstate__()))


def _refuse(hint):
    def reduce(obj, *_args):
        raise TypeError(f"cannot pickle velogrow.{type(obj).__name__}; {hint}")
    return reduce


Surface.__reduce__ = _reduce_surface
Mesh.__reduce__ = _reduce_state
Params.__reduce__ = _reduce_state
StepStats.__reduce__ = _refuse("pickle stats.as_dict() instead")
CheckReport.__reduce__ = _refuse("pickle the Surface, or the fields you need")
_PetriNet.__reduce__ = _refuse("pickle the velogrow.petri.PetriNet that holds it")
