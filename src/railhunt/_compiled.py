"""Shared set-up of the compiled (numba) functions: the decorator and the array form they take.

Every compiled function is cached on disk (``cache=True``: beside the module,
or in numba's user cache directory where that is not writeable), so it is
compiled once per installation. Setting ``NUMBA_DISABLE_JIT=1`` runs them as
plain Python (slow; for debugging).
"""

from __future__ import annotations

import numpy as np
from numba import njit as _njit


def njit(fn):
    """Compile ``fn`` with numba in nopython mode, cached on disk."""
    return _njit(cache=True)(fn)


def arg(a) -> np.ndarray:
    """``a`` as the compiled functions take it: float64, C-contiguous, writeable.

    One array form, so each function is compiled for one signature only.
    """
    return np.require(a, dtype=np.float64, requirements=("C", "W"))
