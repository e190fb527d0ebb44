"""How the kernels are compiled (entry points cached on disk, helpers compiled into them),
and the scalar helpers and limits every loop shares."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar, cast

import numba

F = TypeVar("F", bound=Callable[..., Any])


def _kernel(fn: F) -> F:
    """Compile an entry point (called from Python) with Numba: no Python objects, so the GIL
    is released (frames render on threads); cached on disk where Numba can write (beside this
    file, else its user cache dir). A cached kernel holds the helpers it calls, so only the
    kernels a script uses are loaded. With no writable place (a read-only install and home)
    Numba refuses ``cache=True``; the kernels then compile in every process instead of failing
    the import."""
    try:
        return cast(F, numba.njit(cache=True, nogil=True)(fn))
    except RuntimeError:  # "cannot cache function ...: no locator available"
        return cast(F, numba.njit(nogil=True)(fn))


def _jit(fn: F) -> F:
    """A helper of the kernels: compiled into the kernels that call it (no cache of its own)."""
    return cast(F, numba.njit(nogil=True)(fn))


def _jit_inline(fn: F) -> F:
    """A helper inlined into its caller by Numba itself. Measured: left to LLVM, the per-face
    ``_setup`` and ``_face`` and the per-pixel ``_phong`` stayed calls (10-50% slower)."""
    return cast(F, numba.njit(nogil=True, inline="always")(fn))


# Beyond this, segment endpoints are clipped in float first so that 2 * i * dy fits in int64.
_COORD_LIMIT = float(2**28)
# Coordinates beyond this are skipped like non-finite ones: differences of two would overflow.
_MAX_COORD = 8e307
# Triangles with an edge component this large are rescaled before their cross product.
_SCALE_FROM = 2.0**500


@_jit
def _byte(v: float) -> int:
    """Truncate a 0-255 float colour to int, clamped (NaN -> 0)."""
    if v >= 255.0:
        return 255
    if v >= 0.0:
        return int(v)
    return 0


@_jit
def _clampf(v: float, lo: float, hi: float) -> float:
    """Clamp in float (NaN -> lo) so that the later int conversion cannot overflow."""
    if v >= lo:
        return v if v <= hi else hi
    return lo

