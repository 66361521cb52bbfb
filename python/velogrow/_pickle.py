"""Pickling of Surface (multiprocessing, Dask) through the validated binary
file format: pickle stores the bytes and finds this module's loader by name."""

from ._core import Surface


def _surface_from_bytes(data: bytes) -> Surface:
    return Surface.from_bytes(data)


def _reduce_surface(s: Surface):
    return (_surface_from_bytes, (s.to_bytes(),))


Surface.__reduce__ = _reduce_surface
