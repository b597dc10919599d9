"""Optional numba support for the path-reduction kernels.

Numba is an *optional* compiled dependency.  This module is the only place
that imports it, so the kernels import cleanly without it.

Attributes
----------
HAVE_NUMBA : bool
    ``True`` if ``numba`` could be imported.
JIT_DISABLED : bool
    ``True`` if the environment variable ``KNS_OMPL_DISABLE_JIT`` is set to a
    non-empty value other than ``"0"`` (read once, at import time).
USE_JIT : bool
    ``HAVE_NUMBA and not JIT_DISABLED``: the public kernels dispatch to the
    compiled implementations only when this is ``True``; otherwise they use
    the pure-numpy implementations.

Notes
-----
``jit`` compiles with ``nopython=True, cache=True, nogil=True`` and the
default (strict IEEE) floating-point semantics: no ``fastmath``, hence no
re-association and no FMA contraction, so a compiled loop evaluating the
same expression in the same order as numpy gives bit-identical results.
When ``USE_JIT`` is ``False``, ``jit`` returns the function unchanged
(identity decorator); the decorated functions stay callable as plain,
slow Python.
"""

from __future__ import annotations

import os
from typing import Any, Callable, TypeVar

__all__ = ["HAVE_NUMBA", "JIT_DISABLED", "USE_JIT", "jit"]

# Environment variable that forces the pure-numpy code paths.
ENV_DISABLE_JIT = "KNS_OMPL_DISABLE_JIT"

F = TypeVar("F", bound=Callable[..., Any])

try:  # pragma: no cover - depends on the environment
    import numba as _numba

    HAVE_NUMBA = True
except Exception:  # ImportError, or a numba/numpy version clash
    _numba = None
    HAVE_NUMBA = False

JIT_DISABLED = os.environ.get(ENV_DISABLE_JIT, "").strip() not in ("", "0")
USE_JIT = HAVE_NUMBA and not JIT_DISABLED


def jit(func: F) -> F:
    """Compile ``func`` with numba if available and enabled, else return it.

    Parameters
    ----------
    func : callable
        A function written in the numba ``nopython`` subset.

    Returns
    -------
    callable
        The numba dispatcher (lazily compiled on first call, cached on disk)
        or ``func`` itself when ``USE_JIT`` is ``False``.
    """
    if not USE_JIT:
        return func
    return _numba.njit(cache=True, nogil=True)(func)  # type: ignore[union-attr]
