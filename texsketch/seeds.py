"""Seeds derived from one user seed and the identity of what they are for.

All randomness in texsketch comes from one user seed through
:class:`numpy.random.SeedSequence`. When one seed drives many outputs (a folder of
sketches, the styles × variants of a dataset), each output gets its own seed
derived from ``(seed, key, key, ...)``: the same keys always give the same seed,
different keys give independent ones, whatever the order in which work is done.

>>> derive_seed(7, "house") == derive_seed(7, "house")
True
>>> derive_seed(7, "house") != derive_seed(7, "cat_face")
True
>>> input_key("sketches/png/airplane/12.png")
'airplane/12'
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from .errors import InputError

__all__ = ["derive_seed", "input_key"]

#: Seeds are non-negative 31-bit integers (what every stage accepts).
SEED_MASK = 0x7FFFFFFF


def _key_words(key: str | bytes | int | np.integer) -> list[int]:
    """A key (str, bytes, int) as 32-bit words for ``SeedSequence``'s entropy."""
    if isinstance(key, bool) or not isinstance(key, str | bytes | int | np.integer):
        raise InputError(f"derive_seed: key {key!r} is not a str, bytes or int")
    if isinstance(key, int | np.integer):
        if key < 0:
            raise InputError(f"derive_seed: key {key!r} is negative")
        data = b"i" + int(key).to_bytes(16, "little")
    else:
        data = b"s" + (key.encode("utf-8") if isinstance(key, str) else bytes(key))
    digest = hashlib.sha256(data).digest()
    return [int.from_bytes(digest[i:i + 4], "little") for i in range(0, 16, 4)]


def derive_seed(seed: int, *keys: str | bytes | int) -> int:
    """A seed for one output, derived from the user ``seed`` and the output's identity.

    Parameters
    ----------
    seed : int
        The user seed, ``>= 0``.
    *keys : str, bytes or int
        What the seed is for, e.g. an input's :func:`input_key`, a style name, a
        variant index. Order matters.

    Returns
    -------
    int
        A non-negative 31-bit seed. With no keys this is ``seed`` itself.

    Raises
    ------
    InputError
        A negative or non-integer ``seed``, or a key that is not a str, bytes or a
        non-negative int.

    Examples
    --------
    >>> derive_seed(7)
    7
    >>> derive_seed(7, "house/house", "cel") == derive_seed(7, "house/house", "cel")
    True
    >>> derive_seed(7, "a", "b") == derive_seed(7, "b", "a")
    False
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InputError(f"seed: expected a non-negative integer, got {seed!r}")
    if not keys:
        return int(seed)
    entropy = [int(seed) & 0xFFFFFFFF, int(seed) >> 32]
    for k in keys:
        entropy.extend(_key_words(k))
    state = np.random.SeedSequence(entropy).generate_state(1)
    return int(state[0]) & SEED_MASK


def input_key(source: str | Path | ArrayLike) -> str:
    """A stable identity for one input: the file's stem with its folder, or a content hash.

    Parameters
    ----------
    source : str, Path or array_like
        A sketch file's path, or the sketch itself as an array.

    Returns
    -------
    str
        For a path, ``"<parent folder>/<stem>"`` (the folder keeps ``cat/1.png`` and
        ``dog/1.png`` apart, as in TU-Berlin's class-per-folder layout), or the stem alone
        when there is no folder; for an array, the first 16 hex digits of the sha256 of its
        shape, dtype and bytes.

    Examples
    --------
    >>> input_key("tu-berlin/cat/1.png"), input_key("house.png")
    ('cat/1', 'house')
    >>> input_key(np.zeros((2, 2), np.uint8)) == input_key(np.zeros((2, 2), np.uint8))
    True
    >>> input_key(np.zeros((2, 2), np.uint8)) == input_key(np.zeros((2, 2), np.float32))
    False
    """
    if isinstance(source, str | Path):
        p = Path(source)
        return f"{p.parent.name}/{p.stem}" if p.parent.name else p.stem
    a = np.ascontiguousarray(source)
    h = hashlib.sha256(f"{a.shape}{a.dtype.str}".encode())
    h.update(a.tobytes())
    return h.hexdigest()[:16]
