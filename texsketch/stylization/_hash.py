"""32-bit integer hashing, written so that OSL can reproduce it bit for bit.

Only operations OSL has on its 32-bit ``int``: xor, multiplication modulo 2^32 and
right shifts (OSL shifts signed ints arithmetically, so the mirror masks the shifted
bits: ``(x >> k) & ((1 << (32 - k)) - 1)``). No library random numbers are used in
the shader; everything random is ``hash(lattice coordinates, seed)``.

The mixer is ``lowbias32`` (C. Wellons, "Prospecting for hash functions", 2018).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["lowbias32", "hash2", "hash3", "to_unit", "as_u32"]

U32 = NDArray[np.uint32]
F32 = NDArray[np.float32]

_M1 = np.uint32(0x7FEB352D)
_M2 = np.uint32(0x846CA68B)


def as_u32(x: ArrayLike) -> U32:
    """Integers (possibly negative) → their two's-complement uint32 bit pattern.

    Parameters
    ----------
    x : array_like of int
        Integers of any sign and width; a uint32 array is returned as it is.

    Returns
    -------
    ndarray of uint32
        ``x mod 2**32``.

    Examples
    --------
    >>> as_u32([-1, 0, 5]).tolist()
    [4294967295, 0, 5]
    """
    a = np.asarray(x)
    if a.dtype == np.uint32:
        return a
    return (a.astype(np.int64) & 0xFFFFFFFF).astype(np.uint32)


def lowbias32(x: ArrayLike) -> U32:
    """The lowbias32 integer mixer on uint32.

    ``x ^= x >> 16; x *= 0x7feb352d; x ^= x >> 15; x *= 0x846ca68b; x ^= x >> 16``,
    multiplications modulo 2^32: a bijection of the 32-bit integers whose output bits
    each flip with probability ≈ ½ when one input bit flips.

    Parameters
    ----------
    x : array_like of int
        Integers, taken modulo 2^32 (:func:`as_u32`).

    Returns
    -------
    ndarray of uint32
        The mixed values, same shape as ``x``.

    References
    ----------
    .. [1] C. Wellons, "Prospecting for hash functions", 2018,
       https://nullprogram.com/blog/2018/07/31/.

    Examples
    --------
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


def hash2(i: ArrayLike, j: ArrayLike, seed: ArrayLike) -> U32:
    """Hash of a 2-D lattice point ``(i, j)`` (column, row) under ``seed``.

    ``lowbias32(lowbias32(lowbias32(seed) ^ j) ^ i)``: the deterministic hash h(x_ij)
    of §3.4.3 that decides whether a lattice cell spawns a primitive.

    Parameters
    ----------
    i, j : array_like of int
        Lattice column and row (broadcast together; negative values are fine).
    seed : int or array_like of int
        ξ, the seed.

    Returns
    -------
    ndarray of uint32
        One hash per lattice point.

    References
    ----------
    .. [1] TexSketch, §3.4.3 "Stochastic Primitives" (the hash h).

    Examples
    --------
    >>> h = hash2(np.arange(3), 0, seed=7)
    >>> h.dtype.name, len(set(h.tolist())), bool((hash2(np.arange(3), 0, 7) == h).all())
    ('uint32', 3, True)
    """
    h = lowbias32(as_u32(seed))
    h = lowbias32(h ^ as_u32(j))
    return lowbias32(h ^ as_u32(i))


def hash3(i: ArrayLike, j: ArrayLike, k: ArrayLike, seed: ArrayLike) -> U32:
    """Hash of ``(i, j, k)`` — e.g. lattice cell and impulse number.

    Parameters
    ----------
    i, j : array_like of int
        Lattice column and row.
    k : array_like of int
        Third coordinate (the impulse number of a Gabor cell).
    seed : int or array_like of int
        ξ, the seed.

    Returns
    -------
    ndarray of uint32
        ``lowbias32(hash2(i, j, seed) ^ k)``.

    Examples
    --------
    >>> int(hash3(1, 2, 3, 0)) == int(lowbias32(hash2(1, 2, 0) ^ np.uint32(3)))
    True
    """
    return lowbias32(hash2(i, j, seed) ^ as_u32(k))


def to_unit(h: ArrayLike) -> F32:
    """uint32 hash → float32 in [0, 1): the top 24 bits times 2^-24 (exact in float32).

    Parameters
    ----------
    h : array_like of int
        Hashes (taken modulo 2^32).

    Returns
    -------
    ndarray of float32
        Uniform values in [0, 1).

    Examples
    --------
    >>> float(to_unit(np.uint32(0xFFFFFFFF)))
    0.9999999403953552
    """
    return (as_u32(h) >> np.uint32(8)).astype(np.float32) * np.float32(1.0 / 16777216.0)
