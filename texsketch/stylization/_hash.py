"""32-bit integer hashing, written so that OSL can reproduce it bit for bit.

Only operations OSL has on its 32-bit ``int``: xor, multiplication modulo 2^32 and
right shifts (OSL shifts signed ints arithmetically, so the mirror masks the shifted
bits: ``(x >> k) & ((1 << (32 - k)) - 1)``). No library random numbers are used in
the shader; everything random is ``hash(lattice coordinates, seed)``.

The mixer is ``lowbias32`` (C. Wellons, "Prospecting for hash functions", 2018).
"""

from __future__ import annotations

import numpy as np

__all__ = ["lowbias32", "hash2", "hash3", "to_unit", "as_u32"]

_M1 = np.uint32(0x7FEB352D)
_M2 = np.uint32(0x846CA68B)


def as_u32(x) -> np.ndarray:
    """Integers (possibly negative) → their two's-complement uint32 bit pattern.

    >>> as_u32([-1, 0, 5]).tolist()
    [4294967295, 0, 5]
    """
    a = np.asarray(x)
    if a.dtype == np.uint32:
        return a
    return (a.astype(np.int64) & 0xFFFFFFFF).astype(np.uint32)


def lowbias32(x) -> np.ndarray:
    """The lowbias32 integer mixer on uint32.

    >>> int(lowbias32(np.uint32(1)))
    1753845952
    """
    x = as_u32(x).copy()
    with np.errstate(over="ignore"):
        x ^= x >> np.uint32(16)
        x *= _M1
        x ^= x >> np.uint32(15)
        x *= _M2
        x ^= x >> np.uint32(16)
    return x


def hash2(i, j, seed) -> np.ndarray:
    """Hash of a 2-D lattice point ``(i, j)`` (column, row) under ``seed``; uint32."""
    h = lowbias32(as_u32(seed))
    h = lowbias32(h ^ as_u32(j))
    return lowbias32(h ^ as_u32(i))


def hash3(i, j, k, seed) -> np.ndarray:
    """Hash of ``(i, j, k)`` — e.g. lattice cell and impulse number; uint32."""
    return lowbias32(hash2(i, j, seed) ^ as_u32(k))


def to_unit(h) -> np.ndarray:
    """uint32 hash → float32 in [0, 1): the top 24 bits times 2^-24 (exact in float32).

    >>> float(to_unit(np.uint32(0xFFFFFFFF)))
    0.9999999403953552
    """
    return (as_u32(h) >> np.uint32(8)).astype(np.float32) * np.float32(1.0 / 16777216.0)
