"""Text from models and files: read within a size limit, made safe to print on a terminal.

No NumPy here: ``texsketch styles`` reads style files through :func:`read_text` and
starts in a tenth of a second.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from .errors import InputError

__all__ = ["printable", "read_text", "MAX_TEXT_BYTES"]

# C0 controls but tab, DEL, C1 controls, the bidirectional overrides and isolates that
# can reorder what a terminal shows, zero-width characters that hide text (U+200B-U+200D,
# U+2060, U+FEFF) and lone surrogates (file names that are not UTF-8)
_UNSAFE = re.compile("[\x00-\x08\x0a-\x1f\x7f-\x9f\u061c\u200b-\u200f\u202a-\u202e"
                     "\u2060-\u2069\ufeff\ud800-\udfff]")


def printable(text: object) -> str:
    r"""``text`` with every control character escaped (``\x1b`` → ``\\x1b``).

    Model answers and file contents may hold escape sequences that recolor, move the
    cursor or retitle a terminal; escaped, they print as what they are.

    Parameters
    ----------
    text : object
        Any value; its ``str()`` is escaped.

    Returns
    -------
    str
        C0 controls but tab, DEL, C1 controls, the bidirectional overrides and
        isolates, zero-width characters and lone surrogates as ``\xNN`` / ``\uNNNN``
        escapes; everything else unchanged.

    Examples
    --------
    >>> printable("sky\x1b[2J\nblue")
    'sky\\x1b[2J\\nblue'
    >>> printable("tab\tand é stay")
    'tab\tand é stay'
    """
    return _UNSAFE.sub(lambda m: m.group().encode("unicode_escape").decode("ascii"),
                       str(text))


#: Largest text input read by :func:`read_text` (palettes, colour maps, lists): 64 MiB.
MAX_TEXT_BYTES = 64 << 20


def read_text(path: str | os.PathLike[str], *, name: str) -> str:
    r"""Read a user's UTF-8 text file (palette, colour map, list), or fail in one line.

    Parameters
    ----------
    path : str or path-like
        The file.
    name : str
        The input's name for the message (a parameter or option, e.g. ``"palette"``).

    Returns
    -------
    str
        The file's text.

    Raises
    ------
    InputError
        ``"<name>: '<path>' ..."`` when the file is missing, unreadable, larger than
        :data:`MAX_TEXT_BYTES` or not UTF-8 text (e.g. an image given as a palette).

    Examples
    --------
    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp())
    >>> _ = (d / "p.txt").write_bytes(b"#e63946\n")
    >>> read_text(d / "p.txt", name="palette")
    '#e63946\n'
    >>> _ = (d / "p.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    >>> read_text(d / "p.png", name="palette")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: palette: '.../p.png' is not UTF-8 text (byte 0)
    >>> import shutil; shutil.rmtree(d)
    """
    p = Path(path)
    try:
        size = p.stat().st_size
        if size > MAX_TEXT_BYTES:
            raise InputError(f"{name}: {str(p)!r} is {size} bytes, more than the "
                             f"{MAX_TEXT_BYTES} a text input may have")
        data = p.read_bytes()
    except FileNotFoundError:
        raise InputError(f"{name}: no such file {str(p)!r}") from None
    except OSError as e:
        raise InputError(f"{name}: cannot read {str(p)!r} ({e.strerror or e})") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(f"{name}: {str(p)!r} is not UTF-8 text (byte {e.start})") from None
