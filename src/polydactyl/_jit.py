"""numba's ``njit`` with the compiled kernels cached on disk, and a clean fallback when no cache is writable.

numba keeps compiled kernels beside the source (``__pycache__``) or, when the package folder is read-only, in
the user's cache folder (``~/.cache/numba``, or ``NUMBA_CACHE_DIR``). When neither can be written, numba's own
``njit()`` raises ``RuntimeError: cannot cache function ...: no locator available`` at import time;
here the kernel is compiled in memory instead (compiled again in every process, but working).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from numba import njit as _numba_njit

__all__ = ["njit"]


def njit(*args: Any, **options: Any) -> Any:
    """``numba.njit`` with ``cache=True`` by default, falling back to an in-memory cache (see the module)."""
    options.setdefault("cache", True)

    def decorate(func: Callable[..., Any]) -> Any:
        try:
            return _numba_njit(**options)(func)
        except RuntimeError as exc:
            if not options["cache"] or "no locator available" not in str(exc):
                raise
            return _numba_njit(**{**options, "cache": False})(func)

    if args and callable(args[0]) and len(args) == 1 and not options.keys() - {"cache"}:
        return decorate(args[0])
    if args:
        raise TypeError("polydactyl._jit.njit takes keyword options only (signatures are not used here)")
    return decorate
