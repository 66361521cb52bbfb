"""Which exceptions an operator turns into self.report({'ERROR'}, ...)."""

from . import native
from .session import SessionError


def user_errors():
    """Exception types whose message is meant for the user."""
    vg = native.vg
    types = [SessionError, ValueError, TypeError, OSError, RuntimeError]
    if vg is not None:
        types.insert(0, vg.VelogrowError)
    return tuple(types)


def message(exc):
    text = str(exc) or exc.__class__.__name__
    return text[0].upper() + text[1:] if text else text
