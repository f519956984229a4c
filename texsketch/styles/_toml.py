"""TOML syntax of style files, both ways: read a document, write values and strings."""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from typing import Any

from ..errors import InputError

__all__ = ["read_toml", "flatten", "toml_value", "toml_string"]


def read_toml(text: str, origin: str) -> dict[str, Any]:
    """The TOML document ``text`` as a dict; invalid TOML is one line naming ``origin``."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"{origin}: invalid TOML ({e})") from None
    except RecursionError:  # tomllib recurses into nested inline tables and arrays
        raise InputError(f"{origin}: invalid TOML (nested too deeply)") from None
    except ValueError as e:  # e.g. an integer of more than 4300 digits
        raise InputError(f"{origin}: invalid TOML ({str(e).splitlines()[0][:120]})") from None


def flatten(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """TOML tables flattened into key prefixes: ``[gabor] frequencies`` -> ``gabor_frequencies``."""
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, f"{key}_"))
        else:
            out[key] = v
    return out


def toml_value(v: Any) -> str:
    """A TOML number, boolean or array."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, tuple | list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return repr(v)


def toml_string(v: str) -> str:
    """A TOML basic string: quotes, backslashes and unprintable characters escaped."""
    def esc(c: str) -> str:
        if c in '"\\':
            return "\\" + c
        return c if c.isprintable() else f"\\u{ord(c):04x}" if ord(c) < 0x10000 \
            else f"\\U{ord(c):08x}"
    return '"' + "".join(map(esc, v)) + '"'
