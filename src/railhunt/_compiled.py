"""Shared set-up of the compiled (numba) functions: the decorator and the array form they take.

Every compiled function is cached on disk (``cache=True``: beside the module,
or in numba's user cache directory where that is not writeable), so it is
compiled once per installation. Setting ``NUMBA_DISABLE_JIT=1`` runs them as
plain Python (slow; for debugging).
"""

from __future__ import annotations

import sys

import numpy as np
from numba import njit as _njit
from numba.core import event

_NOTICE = ("railhunt: compiling its numerical kernel (numba; once per installation, about 10-30 s; "
           "later runs load it from the cache)\n")


class _FirstCompileNotice(event.Listener):
    """Say once, on a terminal's standard error, that railhunt's kernel is being compiled.

    It is the one long pause of a first run; output that is not a terminal
    (pipes, files, captured test output) is left alone.
    """

    said = False

    def on_start(self, ev):
        disp = (ev.data or {}).get("dispatcher")
        if not self.said and sys.stderr.isatty() and getattr(getattr(disp, "py_func", None), "__module__", "").startswith("railhunt"):
            type(self).said = True
            sys.stderr.write(_NOTICE)
            sys.stderr.flush()

    def on_end(self, ev):
        pass


event.register("numba:compile", _FirstCompileNotice())


def njit(fn):
    """Compile ``fn`` with numba in nopython mode, cached on disk."""
    return _njit(cache=True)(fn)


def arg(a) -> np.ndarray:
    """``a`` as the compiled functions take it: float64, C-contiguous, writeable.

    One array form, so each function is compiled for one signature only.
    """
    return np.require(a, dtype=np.float64, requirements=("C", "W"))
