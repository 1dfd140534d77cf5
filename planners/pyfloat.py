"""The interpreter's and numpy's float results, in compiled (numba) code: kernels that
replace Python steps must round as those steps did, or the fleet's decisions drift.

CPython's ``math.hypot`` is its own correctly rounded algorithm (not libm's, which numba's
``math.hypot`` calls); numpy's dot of two 2-vectors (``a @ b``, ``np.linalg.norm``) goes
through OpenBLAS, whose kernel for the machine's CPU may fuse one product into the other
(``fma(a1, b1, a0 * b0)`` on some, two plain products on others), so which it does is
found once at import (:data:`NUMPY_DOT`); Python's ``min`` and ``max`` keep the first
argument on ties.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numba
import numpy as np
from numba import types
from numba.extending import intrinsic

_DBL_MIN = 2.2250738585072014e-308


@intrinsic
def fma(typingctx, a, b, c):  # type: ignore[no-untyped-def]
    """``a * b + c`` rounded once (LLVM's fma)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        return builder.fma(*args)

    return sig, codegen


@numba.njit(cache=True, inline="always")
def py_min(a: float, b: float) -> float:
    """Python's ``min(a, b)``: ``a`` unless ``b`` is smaller."""
    return b if b < a else a


@numba.njit(cache=True, inline="always")
def py_max(a: float, b: float) -> float:
    """Python's ``max(a, b)``: ``a`` unless ``b`` is larger."""
    return b if b > a else a


@numba.njit(cache=True)
def py_hypot(x: float, y: float) -> float:
    """CPython's ``math.hypot(x, y)`` (Modules/mathmodule.c, vector_norm), bit for bit for
    every input but subnormal ones."""
    ax, ay = abs(x), abs(y)
    if math.isinf(ax) or math.isinf(ay):
        return math.inf
    if math.isnan(ax) or math.isnan(ay):
        return math.nan
    top = py_max(ax, ay)
    if top == 0.0:
        return top
    _, max_e = math.frexp(top)
    if max_e < -1023:
        return _DBL_MIN * _scaled_norm(x / _DBL_MIN, y / _DBL_MIN, top / _DBL_MIN)
    return _scaled_norm(x, y, top)


@numba.njit(cache=True)
def _scaled_norm(x: float, y: float, top: float) -> float:
    """vector_norm's compensated sum of squares with its square-root correction."""
    _, max_e = math.frexp(top)
    scale = math.ldexp(1.0, -max_e)
    csum, frac1, frac2 = 1.0, 0.0, 0.0
    for v in (x, y):
        s = v * scale
        hi = s * s
        lo = fma(s, s, -hi)
        total = csum + hi
        frac2 += (csum - total) + hi
        csum = total
        frac1 += lo
    h = math.sqrt(csum - 1.0 + (frac1 + frac2))
    hi = -h * h
    lo = fma(-h, h, -hi)
    total = csum + hi
    frac2 += (csum - total) + hi
    csum = total
    frac1 += lo
    r = csum - 1.0 + (frac1 + frac2)
    h += r / (2.0 * h)
    return h / scale


#: How numpy rounds a dot of two 2-vectors on this machine: 0 two plain products summed,
#: 1 ``fma(a1, b1, a0 * b0)``, 2 ``fma(a0, b0, a1 * b1)``.
_DOT_FORMS = (
    lambda a0, a1, b0, b1: a0 * b0 + a1 * b1,
    lambda a0, a1, b0, b1: float(Fraction(a1) * Fraction(b1) + Fraction(a0 * b0)),
    lambda a0, a1, b0, b1: float(Fraction(a0) * Fraction(b0) + Fraction(a1 * b1)),
)


def _numpy_dot_form() -> int:
    """The form numpy's 2-vector dot matches on seeded probes (the plain one if none
    matches them all, which no known kernel does)."""
    rng = np.random.default_rng(0)
    probes = rng.uniform(-50.0, 50.0, (256, 4)).tolist()
    for form in (1, 2, 0):
        if all(
            _DOT_FORMS[form](a0, a1, b0, b1) == float(np.array([a0, a1]) @ np.array([b0, b1]))
            for a0, a1, b0, b1 in probes
        ):
            return form
    return 0


NUMPY_DOT = _numpy_dot_form()


@numba.njit(inline="always")
def np_dot2(a0: float, a1: float, b0: float, b1: float) -> float:
    """numpy's ``(a0, a1) @ (b0, b1)`` on this machine (see :data:`NUMPY_DOT`)."""
    if NUMPY_DOT == 1:
        return fma(a1, b1, a0 * b0)
    if NUMPY_DOT == 2:
        return fma(a0, b0, a1 * b1)
    return a0 * b0 + a1 * b1


@numba.njit(inline="always")
def np_norm2(a0: float, a1: float) -> float:
    """numpy's ``np.linalg.norm((a0, a1))``: the square root of the dot with itself."""
    return math.sqrt(np_dot2(a0, a1, a0, a1))
