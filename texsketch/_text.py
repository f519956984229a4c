"""Text from models and files made safe to print on a terminal."""

from __future__ import annotations

import re

__all__ = ["printable"]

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
