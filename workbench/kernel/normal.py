"""NumPy's float32 standard normals, drawn inside compiled loops (numba).

`Generator.standard_normal(n, dtype=np.float32)` on numpy's default bit generator (PCG64) is
the reference: the same ziggurat (numpy's random_standard_normal_f: 8 bits of table index, a
sign bit, 23 bits of mantissa, the wedge test in double precision, the tail by log1pf; exp
and log1pf from the C library, as numpy calls them) on the same 32-bit stream (numpy's
pcg64_next32: one 64-bit XSL-RR output, the low half first, the high half kept for the next
call). A compiled loop that needs one normal per pixel it selects draws them in its own
order, without an array of n normals first; `PCG64State` carries the bit generator's state
in and back out, so the Generator continues exactly as if numpy had drawn them.
tests/test_normal.py checks the draws and the state after against numpy's.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic

# numpy's ziggurat tables for float32 normals (ziggurat_constants.h), as numba transcribes
# them for its own np.random support; tests/test_normal.py checks the draws against numpy's
from numba.np.random._constants import (
    fi_float,
    ki_float,
    wi_float,
    ziggurat_nor_inv_r_f,
    ziggurat_nor_r_f,
)

_MULT_HI = np.uint64(0x2360ED051FC65DA4)  # PCG_DEFAULT_MULTIPLIER_128
_MULT_LO = np.uint64(0x4385DF649FCCF645)
_MASK32 = np.uint64(0xFFFFFFFF)
_MASK64 = (1 << 64) - 1


class PCG64State:
    """A numpy PCG64 bit generator's state as the compiled draws use it: `words` (6,) uint64
    = state high, state low, increment high, increment low, has_uint32, uinteger."""

    def __init__(self, rng: np.random.Generator):
        st = rng.bit_generator.state
        s, inc = st["state"]["state"], st["state"]["inc"]
        self.words = np.array(
            [s >> 64, s & _MASK64, inc >> 64, inc & _MASK64, st["has_uint32"], st["uinteger"]],
            dtype=np.uint64,
        )

    def store(self, rng: np.random.Generator) -> None:
        """Write the state back into `rng`, which then continues after the compiled draws."""
        w = [int(v) for v in self.words]
        rng.bit_generator.state = {
            "bit_generator": "PCG64",
            "state": {"state": (w[0] << 64) | w[1], "inc": (w[2] << 64) | w[3]},
            "has_uint32": w[4],
            "uinteger": w[5],
        }


def supports(rng: np.random.Generator) -> bool:
    """Whether the compiled draws reproduce `rng` (its bit generator is numpy's PCG64)."""
    return type(rng.bit_generator) is np.random.PCG64


@intrinsic
def _mulhi(typingctx, a, b):
    """The high 64 bits of the 128-bit product of two uint64 (one LLVM i128 multiply)."""
    sig = types.uint64(types.uint64, types.uint64)

    def codegen(context, builder, signature, args):
        i128 = ir.IntType(128)
        prod = builder.mul(builder.zext(args[0], i128), builder.zext(args[1], i128))
        return builder.trunc(builder.lshr(prod, ir.Constant(i128, 64)), ir.IntType(64))

    return sig, codegen


# The state travels as a tuple of six uint64 (PCG64State.words) passed in and returned, so
# that in a loop it stays in registers.


@numba.njit(cache=True, inline="always")
def next_uint32(st):
    """numpy's pcg64_next32: (the next 32-bit draw, the state after)."""
    hi, lo, inc_hi, inc_lo, has, kept = st
    if has != 0:
        return np.uint32(kept), (hi, lo, inc_hi, inc_lo, np.uint64(0), kept)
    # state = state * multiplier + increment (mod 2^128), then the XSL-RR output
    new_lo = lo * _MULT_LO
    new_hi = _mulhi(lo, _MULT_LO) + hi * _MULT_LO + lo * _MULT_HI
    lo = new_lo + inc_lo
    hi = new_hi + inc_hi + (np.uint64(1) if lo < new_lo else np.uint64(0))
    x = hi ^ lo
    rot = hi >> np.uint64(58)
    out = (x >> rot) | (x << ((np.uint64(64) - rot) & np.uint64(63)))
    return np.uint32(out & _MASK32), (hi, lo, inc_hi, inc_lo, np.uint64(1), out >> np.uint64(32))


@numba.njit(cache=True)
def _next_float(st):
    r, st = next_uint32(st)
    return np.float32(r >> np.uint32(8)) * np.float32(1.0 / 16777216.0), st


@numba.njit(cache=True, error_model="numpy")
def _unlikely(st, idx, rabs, x):
    # the ziggurat's rare branches (about 1 draw in 100): the tail beyond r (idx 0) or the
    # wedge test; nan asks the caller to draw again
    if idx == 0:
        while True:
            u, st = _next_float(st)
            xx = -ziggurat_nor_inv_r_f * math.log1p(-u)
            u, st = _next_float(st)
            yy = -math.log1p(-u)
            if yy + yy > xx * xx:
                if (rabs >> np.uint32(8)) & np.uint32(1):
                    return -(ziggurat_nor_r_f + xx), st
                return ziggurat_nor_r_f + xx, st
    u, st = _next_float(st)
    f = (fi_float[idx - 1] - fi_float[idx]) * u + fi_float[idx]
    if np.float64(f) < math.exp(-0.5 * np.float64(x) * np.float64(x)):
        return x, st
    return np.float32(np.nan), st


@numba.njit(cache=True, error_model="numpy", inline="always")
def standard_normal_f(st):
    """numpy's random_standard_normal_f: (one float32 standard normal, the state after)."""
    while True:
        r, st = next_uint32(st)
        idx = r & np.uint32(0xFF)
        rabs = (r >> np.uint32(9)) & np.uint32(0x007FFFFF)
        x = np.float32(rabs) * wi_float[idx]
        if (r >> np.uint32(8)) & np.uint32(1):
            x = -x
        if rabs < ki_float[idx]:
            return x, st
        x, st = _unlikely(st, idx, rabs, x)
        if x == x:
            return x, st


@numba.njit(cache=True, error_model="numpy")
def _fill(words, out):
    st = (words[0], words[1], words[2], words[3], words[4], words[5])
    for i in range(out.shape[0]):
        out[i], st = standard_normal_f(st)
    for i in range(6):
        words[i] = st[i]


def standard_normal(rng: np.random.Generator, n: int) -> np.ndarray:
    """(n,) float32 `rng.standard_normal(n, dtype=np.float32)` drawn by the compiled
    generator (for tests and for callers that want the array); `rng` advances the same."""
    state = PCG64State(rng)
    out = np.empty(n, dtype=np.float32)
    _fill(state.words, out)
    state.store(rng)
    return out
