"""Compiled entry points of a kernel for one explicit signature, for the encode paths.

Calling a numba dispatcher resolves the argument types on every call (about 0.2 us, a fifth of
a tile coder's encode). The entry point of one compiled signature skips that: the caller must
then pass exactly the signature's types (it checks them once, when it validates its arguments).

The batch kernels call the online kernel on rows ``X[r]`` and ``out[r]``. Compiled for
C-contiguous 2-D arrays, those rows would be C-contiguous, and numba would compile the online
kernel, with every kernel under it, a second time for them (about 10 s on a cold cache). So a
batch kernel is compiled for 2-D arrays of any layout (:func:`batch_signature`): its rows then
have the online signature's types, and one specialization serves both paths. (Selective
Kanerva coding has no batch kernel: its batch path calls the online entry point row by row, a
microsecond per row against an encode of several, and a cold cache compiles its tree once.)
"""

from __future__ import annotations

from collections.abc import Callable

from numba import types

__all__ = ["F64_ANY", "I64_ANY", "array", "batch_signature", "entry_point"]

_ENTRIES: dict[tuple, Callable] = {}


def array(dtype: object, ndim: int, readonly: bool = False) -> types.Array:
    """The numba type of a C-contiguous array of ``dtype`` (a numba scalar type)."""
    return types.Array(dtype, ndim, "C", readonly=readonly)


F64_ANY = types.Array(types.float64, 1, "A")
"""A 1-D float64 array in any layout (an observation, possibly a strided view)."""
I64_ANY = types.Array(types.int64, 1, "A")
"""A 1-D int64 array in any layout (an output buffer)."""


def batch_signature(online: tuple) -> tuple:
    """The batch kernel's signature for an ``online`` one: ``(x, ..., out)`` -> ``(X, ..., out)``.

    ``x`` and ``out`` (1-D, any layout) become 2-D arrays of any layout; the rest is shared.
    """
    x, *shared, out = online
    return (x.copy(ndim=2), *shared, out.copy(ndim=2))


def entry_point(kernel: object, signature: tuple) -> Callable:
    """The entry point of ``kernel`` compiled (or loaded from cache) for ``signature``."""
    key = (kernel, signature)
    if key not in _ENTRIES:
        _ENTRIES[key] = kernel.compile(signature)
    return _ENTRIES[key]
