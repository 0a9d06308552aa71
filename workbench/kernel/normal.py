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

from workbench.kernel.pool import THREAD_POOL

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
    # wedge test; nan asks the caller to draw again. Also returns the 32-bit words it used.
    if idx == 0:
        used = 0
        while True:
            u, st = _next_float(st)
            xx = -ziggurat_nor_inv_r_f * math.log1p(-u)
            u, st = _next_float(st)
            yy = -math.log1p(-u)
            used += 2
            if yy + yy > xx * xx:
                if (rabs >> np.uint32(8)) & np.uint32(1):
                    return -(ziggurat_nor_r_f + xx), st, used
                return ziggurat_nor_r_f + xx, st, used
    u, st = _next_float(st)
    f = (fi_float[idx - 1] - fi_float[idx]) * u + fi_float[idx]
    if np.float64(f) < math.exp(-0.5 * np.float64(x) * np.float64(x)):
        return x, st, 1
    return np.float32(np.nan), st, 1


@numba.njit(cache=True, error_model="numpy", inline="always")
def _counted_normal(st):
    # numpy's random_standard_normal_f: (one float32 standard normal, the state after, the
    # 32-bit words it used)
    used = 0
    while True:
        r, st = next_uint32(st)
        used += 1
        idx = r & np.uint32(0xFF)
        rabs = (r >> np.uint32(9)) & np.uint32(0x007FFFFF)
        # the sign bit as a factor +-1 (exact: the same bits as negating): as a branch it is
        # a coin toss the CPU mispredicts every other draw (the draw took twice as long)
        sign = np.float32(1.0) - np.float32(2.0) * np.float32((r >> np.uint32(8)) & np.uint32(1))
        x = (np.float32(rabs) * wi_float[idx]) * sign
        if rabs < ki_float[idx]:
            return x, st, used
        x, st, extra = _unlikely(st, idx, rabs, x)
        used += extra
        if x == x:
            return x, st, used


@numba.njit(cache=True, error_model="numpy", inline="always")
def standard_normal_f(st):
    """numpy's random_standard_normal_f: (one float32 standard normal, the state after)."""
    x, st, _ = _counted_normal(st)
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


# -- the same draws by several threads ------------------------------------------------------
# The stream of 32-bit words is numpy's; where each normal starts in it depends on the
# ziggurat's rare rejections (about 1 normal in 80 uses more than one word), so a thread
# cannot know where its share begins. Each thread jumps the generator to an estimate of it
# (PCG's O(log n) advance) and parses from there as if a normal started at that word; the
# parse that began earlier reads on a little past that point (OVERLAP_WORDS) and the first
# normal both parses start at the same word joins them: from there on they are the same parse
# (a normal is a function of the words from its first on). Mostly the estimate itself is a
# normal's first word; a wrong guess re-joins within a word or two. Should two parses not
# meet, the draw is redone serially (exact either way). The result is the serial draw's.

OVERLAP_WORDS = 64
MIN_PER_THREAD = 4096  # below this many normals per thread, the serial draw is faster


@numba.njit(cache=True, inline="always")
def _mul128(ah, al, bh, bl):
    # (a b) mod 2^128 of two 128-bit numbers as (high, low) uint64 halves
    return _mulhi(al, bl) + ah * bl + al * bh, al * bl


@numba.njit(cache=True, inline="always")
def _add128(ah, al, bh, bl):
    lo = al + bl
    return ah + bh + (np.uint64(1) if lo < al else np.uint64(0)), lo


@numba.njit(cache=True)
def _advance(hi, lo, inc_hi, inc_lo, steps):
    # the 128-bit LCG state after `steps` steps of state * mult + inc, in O(log steps)
    # (Brown 1994, "Random number generation with arbitrary strides"; pcg's advance)
    acc_mh, acc_ml = np.uint64(0), np.uint64(1)
    acc_ph, acc_pl = np.uint64(0), np.uint64(0)
    cur_mh, cur_ml = _MULT_HI, _MULT_LO
    cur_ph, cur_pl = inc_hi, inc_lo
    d = np.uint64(steps)
    while d > np.uint64(0):
        if d & np.uint64(1):
            acc_mh, acc_ml = _mul128(acc_mh, acc_ml, cur_mh, cur_ml)
            acc_ph, acc_pl = _mul128(acc_ph, acc_pl, cur_mh, cur_ml)
            acc_ph, acc_pl = _add128(acc_ph, acc_pl, cur_ph, cur_pl)
        t_h, t_l = _add128(cur_mh, cur_ml, np.uint64(0), np.uint64(1))
        cur_ph, cur_pl = _mul128(t_h, t_l, cur_ph, cur_pl)
        cur_mh, cur_ml = _mul128(cur_mh, cur_ml, cur_mh, cur_ml)
        d >>= np.uint64(1)
    h, l = _mul128(acc_mh, acc_ml, hi, lo)
    return _add128(h, l, acc_ph, acc_pl)


@numba.njit(cache=True, inline="always")
def _output(hi, lo):
    # PCG64's XSL-RR output of a 128-bit state
    x = hi ^ lo
    rot = hi >> np.uint64(58)
    return (x >> rot) | (x << ((np.uint64(64) - rot) & np.uint64(63)))


@numba.njit(cache=True)
def _state_at(st, w):
    # the state whose next draw is the word at position w of st's stream, as numpy would hold
    # it there. Positions count the 32-bit words st hands out: a kept half (has = 1) is word 0.
    hi, lo, inc_hi, inc_lo, has, kept = st
    h0 = np.int64(has)
    if w == 0:
        return st
    if w == h0:  # only the kept half used: the LCG has not moved
        return (hi, lo, inc_hi, inc_lo, np.uint64(0), kept)
    # the last word used, w - 1, is half (w - 1 - h0) % 2 (0: low) of output m (1-based)
    m = (w - 1 - h0) // 2 + 1
    hi, lo = _advance(hi, lo, inc_hi, inc_lo, m)
    kept = _output(hi, lo) >> np.uint64(32)
    has = np.uint64(1) if (w - 1 - h0) % 2 == 0 else np.uint64(0)
    return (hi, lo, inc_hi, inc_lo, has, kept)


@numba.njit(cache=True, error_model="numpy")
def _parse(st, begin, end, vals, pos):
    # normals parsed from the word `begin` on (st: the state before it) while they start
    # before `end`: values and first words; pos[count] is the word after the last
    p, k = begin, 0
    while p < end:
        x, st, used = _counted_normal(st)
        vals[k] = x
        pos[k] = p
        p += used
        k += 1
    pos[k] = p
    return k


@numba.njit(cache=True)
def _meet(pos_a, first, count_a, pos_b, count_b, begin_b):
    # (i, j): the first normal of parse a at or after word begin_b (from index `first` on)
    # that parse b also starts at the same word; (-1, -1) if they do not meet
    i, j = first, 0
    while i < count_a and pos_a[i] < begin_b:
        i += 1
    while i < count_a and j < count_b:
        if pos_a[i] == pos_b[j]:
            return i, j
        if pos_a[i] < pos_b[j]:
            i += 1
        else:
            j += 1
    return -1, -1


@numba.njit(cache=True)
def _begins(total, threads, h0):
    # (threads + 1,) the words where the parses begin, `total` last: even shares, each on a
    # low half (the LCG steps just before it), h0 the kept half's flag
    begins = np.empty(threads + 1, dtype=np.int64)
    begins[0] = 0
    for t in range(1, threads):
        w = (t * total) // threads
        begins[t] = h0 + 2 * ((w - h0) // 2)
    begins[threads] = total
    return begins


@numba.njit(cache=True, error_model="numpy")
def _parse_from(words, begin, end, vals, pos):
    st = (words[0], words[1], words[2], words[3], words[4], words[5])
    return _parse(_state_at(st, begin), begin, end, vals, pos)


@numba.njit(cache=True, error_model="numpy", parallel=True)
def _parse_threads(words, begins, overlap, vals, pos, counts):
    # parse t from word begins[t], reading `overlap` words past the next one's begin
    threads = counts.shape[0]
    for t in numba.prange(threads):
        end = begins[t + 1] + (overlap if t + 1 < threads else 0)
        counts[t] = _parse_from(words, begins[t], end, vals[t], pos[t])


@numba.njit(cache=True, error_model="numpy")
def _fill_threads(words, out, total, overlap, vals, pos, counts):
    # out[:] = the serial draw from state `words`, which is updated to the state after it;
    # `total`: the words the parses cover (an estimate; more are drawn serially if short);
    # vals, pos, counts: the parses' space (threads rows, `_space`). False if two parses did
    # not meet (then nothing is updated: the caller draws serially).
    n = out.shape[0]
    threads = counts.shape[0]
    st0 = (words[0], words[1], words[2], words[3], words[4], words[5])
    h0 = np.int64(words[4])
    begins = _begins(total, threads, h0)
    _parse_threads(words, begins, overlap, vals, pos, counts)
    k, first = 0, 0  # normals written; where parse t's exact normals begin (it met t - 1)
    for t in range(threads):
        stop, next_first = counts[t], 0
        if t + 1 < threads:
            stop, next_first = _meet(
                pos[t], first, counts[t], pos[t + 1], counts[t + 1], begins[t + 1]
            )
            if stop < 0:
                return False
        take = min(stop - first, n - k)
        out[k : k + take] = vals[t, first : first + take]
        k += take
        if k == n:
            st = _state_at(st0, pos[t, first + take])  # the word after the n-th normal
            for m in range(6):
                words[m] = st[m]
            return True
        first = next_first
    # the estimate of the words fell short (rare): the rest serially after the last parse
    st = _state_at(st0, pos[threads - 1, counts[threads - 1]])
    while k < n:
        out[k], st = standard_normal_f(st)
        k += 1
    for m in range(6):
        words[m] = st[m]
    return True


def standard_normal_threads(rng: np.random.Generator, n: int, threads: int) -> np.ndarray:
    """`standard_normal(rng, n)` drawn by up to `threads` of numba's threads (`fill_threads`)."""
    out = np.empty(n, dtype=np.float32)
    fill_threads(rng, out, threads)
    return out


def fill_threads(rng: np.random.Generator, out: np.ndarray, threads: int) -> None:
    """Fill `out` (n,) float32 with `rng.standard_normal(n, dtype=np.float32)`, drawn by up to
    `threads` of numba's threads: the same normals bit for bit, `rng` left in the same state
    (drawn serially where there are too few normals to share, or should two parses not
    meet). One parallel call at a time per process (numba's default thread pool)."""
    n = out.shape[0]
    threads = max(1, min(int(threads), n // MIN_PER_THREAD))
    state = PCG64State(rng)
    total = n + n // 64 + 16  # words for n normals: a little over the expected n + n / 80
    drawn = False
    if threads > 1 and THREAD_POOL.acquire(blocking=False):
        try:
            drawn = _fill_threads(state.words, out, total, OVERLAP_WORDS, *_space(threads, total))
        finally:
            THREAD_POOL.release()
    if not drawn:
        _fill(state.words, out)
    state.store(rng)


_SPACE: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}


def _space(threads: int, total: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The parses' arrays for `threads` parses of `total` words, kept between calls (made per
    call they cost ~15 % of a frame's draw; used under THREAD_POOL only)."""
    cap = total // threads + 2 + OVERLAP_WORDS
    vals, pos, counts = _SPACE.get(threads, (np.empty((threads, 0), np.float32), None, None))
    if vals.shape[1] < cap:
        cap = max(cap, 2 * vals.shape[1])
        vals = np.empty((threads, cap), dtype=np.float32)
        pos = np.empty((threads, cap + 1), dtype=np.int64)
        counts = np.zeros(threads, dtype=np.int64)
        _SPACE[threads] = (vals, pos, counts)
    return vals, pos, counts
