"""The input layer: every public function converts its numeric arguments here, before any kernel runs.

Nothing is silently coerced: strings, booleans, complex numbers, ``None`` and arbitrary objects are
refused where numbers are expected (numpy would turn ``"0.5"`` into 0.5 and ``True`` into 1.0); ragged
lists, NaN and infinity are refused with the argument's name and the fix. All errors are
:class:`~polydactyl.errors.InvalidInputError`.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

from ._typing import FloatArray
from .errors import InvalidInputError

__all__ = ["integer", "make_rng", "real_array", "real_scalar"]


def _kind_error(name: str, what: str, got: str) -> InvalidInputError:
    return InvalidInputError(f"{name} must be {what}, got {got}")


def real_array(x: Any, name: str, *, ndim: int | tuple[int, ...] | None = None,
               last: int | tuple[int, ...] | None = None, finite: bool = True,
               what: str | None = None) -> FloatArray:
    """``x`` as a float64 array of real numbers, or a clear error.

    Parameters
    ----------
    x : array-like
    name : str
        The argument's name, for the message.
    ndim : int or tuple of int, optional
        Allowed numbers of dimensions.
    last : int or tuple of int, optional
        Allowed lengths of the last axis.
    finite : bool
        Refuse NaN and infinity.
    what : str, optional
        The expected form, for messages (default from ``ndim`` and ``last``).
    """
    form = what or _form(ndim, last)
    if x is None or isinstance(x, (str, bytes)):
        raise _kind_error(name, form, f"{type(x).__name__} {x!r}"[:80])
    try:
        a = np.asarray(x)
    except (ValueError, TypeError) as exc:
        raise InvalidInputError(f"{name} must be {form}; its rows have different lengths (a ragged list?): "
                                f"{str(exc).splitlines()[0][:120]}") from None
    k = a.dtype.kind
    if k == "O":
        if not all(isinstance(v, numbers.Real) and not isinstance(v, bool) for v in a.ravel().tolist()):
            raise _kind_error(name, form, "an array of non-numbers (objects)")
        a = a.astype(np.float64)
        k = "f"
    if k == "c":
        raise _kind_error(name, form, "complex numbers; pass real numbers")
    if k in "USV":
        raise _kind_error(name, form, "strings; convert them to numbers first")
    if k == "b":
        raise _kind_error(name, form, "booleans")
    if k not in "fiu":
        raise _kind_error(name, form, f"dtype {a.dtype}")
    a = np.asarray(a, dtype=np.float64)
    if ndim is not None and a.ndim not in ((ndim,) if isinstance(ndim, int) else ndim):
        raise InvalidInputError(f"{name} must be {form}, got shape {a.shape}")
    if last is not None and (a.ndim == 0 or a.shape[-1] not in ((last,) if isinstance(last, int) else last)):
        raise InvalidInputError(f"{name} must be {form}, got shape {a.shape}")
    if finite and a.size and not np.all(np.isfinite(a)):
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(a))[0])
        raise InvalidInputError(f"{name} contains NaN or infinity (first at index {bad}); fix or drop it")
    return a


def _form(ndim: int | tuple[int, ...] | None, last: int | tuple[int, ...] | None) -> str:
    if ndim == 0:
        return "a real number"
    lst = "" if last is None else (f" with last axis {last}" if isinstance(last, int)
                                   else " with last axis " + " or ".join(map(str, last)))
    if ndim is None:
        return "an array of real numbers" + lst
    nd = ndim if isinstance(ndim, int) else "/".join(map(str, ndim))
    return f"a {nd}-dimensional array of real numbers{lst}"


def _number(x: Any, name: str, kind: type, what: str) -> Any:
    """``x`` (a 0-d array unwrapped) if it is a ``kind`` number and not a boolean, else a clear error."""
    if isinstance(x, np.ndarray) and x.ndim == 0:
        x = x[()]
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, kind):
        got = "a boolean" if isinstance(x, (bool, np.bool_)) else f"{type(x).__name__} {x!r}"[:80]
        raise _kind_error(name, what, got)
    return x


def real_scalar(x: Any, name: str, *, lo: float | None = None, hi: float | None = None,
                lo_open: bool = False, hi_open: bool = False, finite: bool = True) -> float:
    """``x`` as a Python float in ``[lo, hi]`` (ends open when asked), or a clear error.

    Accepts Python and numpy real numbers and 0-d arrays; refuses bools, strings, complex, ``None``,
    sequences, NaN (always) and infinity (when ``finite``).
    """
    v = float(_number(x, name, numbers.Real, "a real number"))
    if math.isnan(v) or (finite and math.isinf(v)):
        raise InvalidInputError(f"{name} must be a finite real number, got {v}")
    below = lo is not None and (v <= lo if lo_open else v < lo)
    above = hi is not None and (v >= hi if hi_open else v > hi)
    if (below or above) and lo is not None and hi is not None:
        raise InvalidInputError(f"{name} must be in {'(' if lo_open else '['}{lo:g}, {hi:g}"
                                f"{')' if hi_open else ']'}, got {v:g}")
    if below:
        raise InvalidInputError(f"{name} must be {'>' if lo_open else '>='} {lo:g}, got {v:g}")
    if above:
        raise InvalidInputError(f"{name} must be {'<' if hi_open else '<='} {hi:g}, got {v:g}")
    return v


def integer(x: Any, name: str, *, lo: int | None = None, hi: int | None = None) -> int:
    """``x`` as a Python int in ``[lo, hi]``, or a clear error (floats, bools and strings are refused)."""
    v = int(_number(x, name, numbers.Integral, "an integer"))
    if lo is not None and v < lo:
        raise InvalidInputError(f"{name} must be >= {lo}, got {v}")
    if hi is not None and v > hi:
        raise InvalidInputError(f"{name} must be <= {hi} (a limit on the work one call may ask for), got {v}")
    return v


def make_rng(seed: Any) -> np.random.Generator:
    """A numpy Generator from a non-negative integer seed, a Generator (returned as it is) or None."""
    if isinstance(seed, np.random.Generator):
        return seed
    if seed is not None and (isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer))):
        raise InvalidInputError(f"seed must be an integer, a numpy Generator or None, got {seed!r}")
    if seed is not None and seed < 0:
        raise InvalidInputError(f"seed must be a non-negative integer, got {seed}")
    return np.random.default_rng(seed)
