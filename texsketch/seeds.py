"""Seeds: the one place where a seed is checked, split and derived.

All randomness in texsketch comes from one user seed through
:class:`numpy.random.SeedSequence`:

- :func:`check_seed` is the one check of a seed every entry point runs (``colorize``,
  ``generate``, ``plan_colors``, ``describe``, ``stylize`` ...): an integer in
  ``[0, 2**63)``, NumPy integers included, ``bool``/floats/strings refused, one message.
- :func:`split_seed` splits one seed into independent stage or component seeds
  (:data:`SEED_MASK`-wide): ``colorize`` into its colour, light and shader seeds, the
  shader into one per primitive.
- :func:`derive_seed` derives one output's seed from ``(seed, key, key, ...)`` when one
  seed drives many outputs (a folder of sketches, the styles × variants of a dataset):
  the same keys always give the same seed, different keys independent ones, whatever the
  order in which work is done.

>>> derive_seed(7, "house") == derive_seed(7, "house")
True
>>> derive_seed(7, "house") != derive_seed(7, "cat_face")
True
>>> split_seed(7, 3) == split_seed(7, 3)
True
>>> input_key("sketches/png/airplane/12.png")
'airplane/12'
"""

from __future__ import annotations

import hashlib
import numbers
import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .errors import InputError

__all__ = ["check_seed", "split_seed", "derive_seed", "input_key", "MAX_SEED", "SEED_MASK"]

#: User seeds are non-negative integers below 2**63 (what every ``SeedSequence`` consumer
#: and the 64-bit entropy of :func:`derive_seed` take).
MAX_SEED = 2**63 - 1

#: Split and derived seeds are non-negative 31-bit integers (what the shader's integer
#: hashes and every stage accept).
SEED_MASK = 0x7FFFFFFF


def check_seed(seed: Any, name: str = "seed") -> int:
    """A seed: an integer in [0, 2**63) (``bool``, floats and strings refused).

    The one check of a user seed; every entry point runs it, so ``np.int64(3)`` is 3
    everywhere and ``2**70`` is refused everywhere, with the same message.

    Parameters
    ----------
    seed : int
        The value to check (a Python or NumPy integer).
    name : str
        The parameter's name for the message.

    Returns
    -------
    int
        ``seed`` as a Python ``int``.

    Raises
    ------
    InputError
        Not a non-negative integer below 2**63.

    Examples
    --------
    >>> check_seed(np.int64(7))
    7
    >>> check_seed(-1)
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: seed: expected a non-negative integer, got -1
    >>> check_seed(2**70)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: seed: expected a non-negative integer below 2**63, got 118...
    """
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or int(seed) < 0:
        raise InputError(f"{name}: expected a non-negative integer, got {seed!r}")
    if int(seed) > MAX_SEED:
        raise InputError(f"{name}: expected a non-negative integer below 2**63, got {seed!r}")
    return int(seed)


def split_seed(seed: int, n: int, *, salt: int | None = None) -> tuple[int, ...]:
    """``n`` independent 31-bit seeds from one seed (``SeedSequence.generate_state``).

    Parameters
    ----------
    seed : int
        The seed to split (:func:`check_seed`).
    n : int
        How many seeds.
    salt : int, optional
        A constant that keeps this split apart from another split of the same seed
        (the shader's components use one); the entropy is then ``[seed, salt]``.

    Returns
    -------
    tuple of int
        ``n`` seeds in ``[0, 2**31)``, each word of the state masked with
        :data:`SEED_MASK`.

    Raises
    ------
    InputError
        A bad seed.

    Examples
    --------
    >>> colors, light, shader = split_seed(3, 3)
    >>> len({colors, light, shader}), split_seed(3, 3, salt=1) != (colors, light, shader)
    (3, True)
    """
    seed = check_seed(seed)
    entropy: int | list[int] = seed if salt is None else [seed, int(salt)]
    state = np.random.SeedSequence(entropy).generate_state(int(n))
    return tuple(int(w) & SEED_MASK for w in state)


def _key_words(key: str | bytes | int | np.integer) -> list[int]:
    """A key (str, bytes, int) as 32-bit words for ``SeedSequence``'s entropy."""
    if isinstance(key, bool) or not isinstance(key, str | bytes | int | np.integer):
        raise InputError(f"derive_seed: key {key!r} is not a str, bytes or int")
    if isinstance(key, int | np.integer):
        if key < 0:
            raise InputError(f"derive_seed: key {key!r} is negative")
        data = b"i" + int(key).to_bytes(16, "little")
    else:
        # os.fsencode: UTF-8 for text, and the original bytes of a file name that is not
        # UTF-8 (decoded with surrogate escapes), which .encode("utf-8") refuses
        data = b"s" + (os.fsencode(key) if isinstance(key, str) else bytes(key))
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
        A bad ``seed`` (:func:`check_seed`), or a key that is not a str, bytes or a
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
    seed = check_seed(seed)
    if not keys:
        return seed
    entropy = [seed & 0xFFFFFFFF, seed >> 32]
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
