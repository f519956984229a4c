"""The self-contained HTML rating form (inline CSS and JS; images relative to STUDY_DIR).

The form embeds the blinded part of the design (:func:`public_design`).
Opened from a collector (``study serve``) it POSTs the responses to ``api/submit``;
opened from ``file://`` or a static host without a collector it offers them as a
CSV download. Participant, study and session ids are read from Prolific-style URL
parameters (``PROLIFIC_PID``, ``STUDY_ID``, ``SESSION_ID``; ``participant`` and
``slot`` are accepted too).
"""

from __future__ import annotations

import html
import json
import re
from importlib import resources
from pathlib import Path
from typing import Any

from texsketch.io import write_text

__all__ = ["public_design", "render_form", "write_form"]


def public_design(design: dict[str, Any]) -> dict[str, Any]:
    """The part of a design the form needs, without method or sketch names (blinded)
    and without the completion secret (``study.collect`` returns a participant's code
    on submission).

    Parameters
    ----------
    design : dict
        A design, as :func:`study.design.design_study` returns it.

    Returns
    -------
    public : dict
        ``study_id, title, consent, instructions, criteria, scale_labels``, ``items``
        (item id -> image and sketch paths, no method or sample, in item-id order,
        unrelated to the method order), ``attention_checks``
        (without the expected answers) and ``slots`` (each slot's page sequence).

    Examples
    --------
    >>> import tempfile
    >>> from study.design import example_study
    >>> tmp = tempfile.TemporaryDirectory()
    >>> study_dir, design = example_study(tmp.name)
    >>> public = public_design(design)
    >>> sorted(public["items"][next(iter(public["items"]))])
    ['image', 'sketch']
    >>> "completion_secret" in str(public), "Ours" in str(public)
    (False, False)
    >>> tmp.cleanup()
    """
    sketch_of = {}
    for rec in design["samples"]:
        for iid in rec["items"].values():
            sketch_of[iid] = rec["sketch"]
    return {
        "study_id": design["study_id"],
        "title": design["title"],
        "consent": design["consent"],
        "instructions": design["instructions"],
        "criteria": design["criteria"],
        "scale_labels": design["scale_labels"],
        # sorted by the (secret, random) item id: the design lists them per sample in
        # method order, which would tell the methods apart
        "items": {i: {"image": design["items"][i]["image"], "sketch": sketch_of[i]}
                  for i in sorted(design["items"])},
        "attention_checks": [
            {"id": c["id"], "instruction": c["instruction"]} for c in design["attention_checks"]
        ],
        "slots": [s["sequence"] for s in design["participants"]],
        # no completion secret: the collector hands out codes after accepted submissions
    }


def render_form(design: dict[str, Any]) -> str:
    """The form's HTML for a design (a ``design.json`` dict).

    Parameters
    ----------
    design : dict
        A design, as :func:`study.design.design_study` returns it.

    Returns
    -------
    str
        One self-contained HTML page (inline CSS and JS) that embeds
        :func:`public_design` as inert JSON; the title is HTML-escaped.

    Examples
    --------
    >>> import tempfile
    >>> from study.design import example_study
    >>> tmp = tempfile.TemporaryDirectory()
    >>> study_dir, design = example_study(tmp.name)
    >>> page = render_form({**design, "title": "Sketches </script> & colors"})
    >>> page.startswith("<!DOCTYPE html>"), "<title>Sketches &lt;/script&gt; &amp; colors" in page
    (True, True)
    >>> tmp.cleanup()
    """
    template = resources.files("study").joinpath("templates/form.html").read_text("utf-8")
    payload = json.dumps(public_design(design), separators=(",", ":"))
    # keep the JSON inert inside <script>: no "</script>" or "<!--" can close it
    payload = payload.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
    # one pass over the template: a marker inside the title stays text
    values = {"__TITLE__": html.escape(design["title"]), "__DESIGN__": payload}
    return re.sub("__TITLE__|__DESIGN__", lambda m: values[m.group()], template)


def write_form(design: dict[str, Any], path: Path | str) -> Path:
    """Write :func:`render_form` to ``path``.

    Parameters
    ----------
    design : dict
        A design, as :func:`study.design.design_study` returns it.
    path : path-like
        The HTML file to write (atomically; usually ``STUDY_DIR/index.html``).

    Returns
    -------
    Path
        ``path``.

    Examples
    --------
    >>> import tempfile
    >>> from study.design import example_study
    >>> tmp = tempfile.TemporaryDirectory()
    >>> study_dir, design = example_study(tmp.name)
    >>> out = write_form(design, Path(tmp.name) / "copy.html")
    >>> out.read_text("utf-8") == (study_dir / "index.html").read_text("utf-8")
    True
    >>> tmp.cleanup()
    """
    path = Path(path)
    write_text(path, render_form(design))
    return path
