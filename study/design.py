"""Study design: pair the methods' outputs, fix every participant's order, write the form.

``design_study`` pairs each method's output images with the input sketches by
file stem, selects the samples, blinds the method names (images are copied
under random names), fixes for each participant slot a randomised sample order
and counterbalanced method positions (a Williams square: every method in every
position and every method immediately after every other equally often; which
method each symbol of the square stands for is secret), places
instructed-response attention checks, and writes ``design.json`` (the whole
design, including the unblinding key) and ``index.html`` (the self-contained
form) into the study directory. The seed fixes the sample selection, the orders and
the attention checks (the design); every name a participant can see (image names,
item ids, the study id), the square's method labels and the secret behind the
per-participant completion codes (:func:`completion_code`) come from
:mod:`secrets`, so nothing in the public form lets anyone derive them.
:func:`example_inputs` writes a tiny set of inputs to try it on, :func:`example_study`
a tiny study (for the form and the collector).

References
----------
.. [1] TexSketch, §4 "Results and Comparison": 40 participants rate the outputs of
   three methods on 15 sketches, five criteria, a 1-5 scale.
.. [2] E. J. Williams, "Experimental designs balanced for the estimation of residual
   effects of treatments", Australian Journal of Scientific Research, Series A 2(2),
   149-168, 1949.
"""

from __future__ import annotations

import base64
import hashlib
import hmac
import json
import secrets
import shutil
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from texsketch.constants import STUDY_PARTICIPANTS, STUDY_SAMPLES
from texsketch.errors import InputError
from texsketch.io import save_image, write_text
from texsketch.seeds import check_seed
from texsketch.settings import Settings, setting

from .form import public_design, write_form
from .reference import CRITERIA, SCALE_LABELS

__all__ = ["williams_square", "pair_outputs", "design_study", "load_design", "public_design",
           "example_inputs", "example_study", "StudySettings", "completion_code"]

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".webp", ".gif")
DESIGN_FILE = "design.json"
FORM_FILE = "index.html"
IMAGE_DIR = "images"

CONSENT = (
    "This study is part of research on automatic colorization of line sketches. You will "
    "see {n_items} colored images, each next to the line sketch it was made from, and rate "
    "each on five criteria. It takes about {minutes} minutes. Participation is voluntary; "
    "you may stop at any time by closing the page, and nothing is stored until you submit. "
    "We record your ratings, the time you spend on each page and the participant, study and "
    "session identifiers in the address of this page; no other personal data. Results are "
    "reported only in aggregate. By clicking 'I agree' you confirm that you are 18 or older "
    "and consent to take part."
)
INSTRUCTIONS = (
    "Each page shows an input line sketch (left) and one colored result made from it "
    "(right). The results come from different methods, in an order that varies; judge each "
    "one on its own. Rate it from 1 to 5 (1 poor, 2 fair, 3 average, 4 good, 5 excellent) "
    "on each of the five criteria below. All five ratings are required. Keyboard: Tab moves "
    "between criteria, the arrow keys or 1-5 choose a rating, Enter goes to the next page. "
    "A few pages ask you to pick a particular answer, to check that instructions are read."
)


def williams_square(n: int) -> NDArray[np.int_]:
    """A Williams design for ``n`` treatments (rows = sequences, columns = positions).

    Every treatment occurs equally often in every position, and every ordered
    pair of distinct treatments occurs equally often in adjacent positions
    (first-order carry-over balance). For odd ``n`` this needs ``2 n`` rows
    (the square and its mirror image), for even ``n`` it needs ``n``. The first
    row is ``0, 1, n-1, 2, n-2, ...``; row ``i`` adds ``i`` modulo ``n`` [1]_.

    Parameters
    ----------
    n : int
        Number of treatments, >= 1.

    Returns
    -------
    square : (n, n) or (2n, n) ndarray of int
        Treatment indices ``0..n-1``.

    Raises
    ------
    InputError
        If ``n < 1``.

    References
    ----------
    .. [1] E. J. Williams, "Experimental designs balanced for the estimation of
       residual effects of treatments", Australian Journal of Scientific Research,
       Series A 2(2), 149-168, 1949.

    Examples
    --------
    Four treatments: each in each column once, and each ordered pair (``0, 1``,
    ``1, 0``, ``0, 3``, ...) side by side exactly once:

    >>> williams_square(4)
    array([[0, 1, 3, 2],
           [1, 2, 0, 3],
           [2, 3, 1, 0],
           [3, 0, 2, 1]])

    Three need the mirror image as well:

    >>> williams_square(3)
    array([[0, 1, 2],
           [1, 2, 0],
           [2, 0, 1],
           [2, 1, 0],
           [0, 2, 1],
           [1, 0, 2]])
    """
    n = int(n)
    if n < 1:
        raise InputError(f"williams_square: n must be >= 1, got {n}")
    order = [0]
    lo, hi = 1, n - 1
    for k in range(1, n):
        if k % 2:
            order.append(lo)
            lo += 1
        else:
            order.append(hi)
            hi -= 1
    first = np.array(order)
    square = (first[None, :] + np.arange(n)[:, None]) % n
    if n % 2 and n > 1:
        square = np.vstack([square, square[:, ::-1]])
    return square


def _images(folder: Path, what: str) -> dict[str, Path]:
    if not folder.is_dir():
        raise InputError(f"{what}: {folder} is not a directory")
    found = {}
    for p in sorted(folder.iterdir()):
        if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES:
            if p.stem in found:
                raise InputError(f"{what}: two images with the stem {p.stem!r} in {folder}")
            found[p.stem] = p
    if not found:
        raise InputError(f"{what}: no images ({', '.join(IMAGE_SUFFIXES)}) in {folder}")
    return found


def pair_outputs(sketches: Path | str,
                 methods: Mapping[str, Path | str]) -> dict[str, dict[str, Any]]:
    """Pair every method's output with its input sketch by file stem.

    Parameters
    ----------
    sketches : path-like
        Directory of the input sketches.
    methods : dict of str -> path-like
        Method name -> directory of that method's outputs, named like the sketches.

    Returns
    -------
    pairs : dict of str -> dict
        ``{stem: {"sketch": Path, "outputs": {method: Path}}}`` for the stems present
        in the sketch directory and in every method directory, sorted by stem.

    Raises
    ------
    InputError
        Fewer than two methods, a directory that is missing or holds no images, or
        two images with one stem in a directory.

    Examples
    --------
    >>> import tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> sketches, methods = example_inputs(tmp.name)
    >>> _ = shutil.copy(sketches / "cat.png", sketches / "extra.png")  # no output has it
    >>> pairs = pair_outputs(sketches, methods)
    >>> list(pairs), pairs["cat"]["outputs"]["Ours"].name
    (['cat', 'dog', 'fish'], 'cat.png')
    >>> tmp.cleanup()
    """
    if len(methods) < 2:
        raise InputError(f"--method: need at least two methods, got {len(methods)}")
    sk = _images(Path(sketches), "--sketches")
    outs = {m: _images(Path(d), f"--method {m}") for m, d in methods.items()}
    common = sorted(set(sk).intersection(*[set(o) for o in outs.values()]))
    return {s: {"sketch": sk[s], "outputs": {m: outs[m][s] for m in methods}} for s in common}


def example_inputs(root: Path | str, *, stems: Sequence[str] = ("cat", "dog", "fish"),
                   methods: Sequence[str] = ("Ours", "Other"),
                   size: int = 8) -> tuple[Path, dict[str, Path]]:
    """Write a tiny set of input sketches and method outputs to try the study tools on.

    Flat-colour ``size`` x ``size`` PNGs, one per stem in ``root/sketches`` (white) and
    in ``root/<method>`` (one grey level per method and stem), named by stem like real
    outputs, so :func:`design_study` and ``study design`` can pair them.

    Parameters
    ----------
    root : path-like
        Directory to write into (created).
    stems : sequence of str, optional
        File stems of the sketches.
    methods : sequence of str, optional
        Method names; each gets a directory of the same name, lower-cased.
    size : int, optional
        Side of every image in pixels.

    Returns
    -------
    sketches : Path
        The sketch directory.
    methods : dict of str -> Path
        Method name -> its output directory, as :func:`design_study` takes it.

    Examples
    --------
    >>> import tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> sketches, methods = example_inputs(tmp.name)
    >>> sorted(p.name for p in sketches.iterdir()), {m: d.name for m, d in methods.items()}
    (['cat.png', 'dog.png', 'fish.png'], {'Ours': 'ours', 'Other': 'other'})
    >>> tmp.cleanup()
    """
    root = Path(root)
    folders = {"": root / "sketches", **{m: root / m.lower() for m in methods}}
    for k, (m, folder) in enumerate(folders.items()):
        folder.mkdir(parents=True, exist_ok=True)
        for j, stem in enumerate(stems):
            value = 255 if not m else 40 + (37 * k + 11 * j) % 180
            save_image(folder / f"{stem}.png", np.full((size, size, 3), value, np.uint8))
    return folders[""], {m: folders[m] for m in methods}


_ALPHABET = "abcdefghijkmnpqrstuvwxyz23456789"


def _token(n: int = 12) -> str:
    """A name nobody can predict (from :mod:`secrets`, never from the design seed)."""
    return "".join(secrets.choice(_ALPHABET) for _ in range(n))


def completion_code(design: Mapping[str, Any], participant: str) -> str:
    """The completion code of one participant: an HMAC of the id with the study's secret.

    The collector shows it after accepting the participant's responses and
    ``study export`` writes it beside every row, so a researcher can check the code a
    participant reports (a made-up id gets a code for that id only, which matches no
    real participant). The secret (``design.json``'s ``completion_secret``) is never
    served.

    Parameters
    ----------
    design : dict
        A design, as :func:`design_study` returns it.
    participant : str
        The participant id.

    Returns
    -------
    str
        Ten characters of ``A-Z2-7`` (base32 of HMAC-SHA256 of ``study_id:participant``);
        for a design made before per-participant codes, its one study-wide code.

    Examples
    --------
    >>> d = {"study_id": "st-x", "completion_secret": "00" * 32}
    >>> completion_code(d, "p1") == completion_code(d, "p1") != completion_code(d, "p2")
    True
    >>> len(completion_code(d, "p1"))
    10
    """
    if "completion_secret" not in design:  # a design made before per-participant codes
        return str(design["completion_code"])
    key = bytes.fromhex(design["completion_secret"])
    msg = f"{design['study_id']}:{participant}".encode()
    return base64.b32encode(hmac.new(key, msg, hashlib.sha256).digest()).decode()[:10]


@dataclass(frozen=True)
class StudySettings(Settings):
    """The numbers of a study design, with their valid ranges (§4: 40 participants, 15
    sketches).
    """

    where = "design_study"

    samples: int = setting(STUDY_SAMPLES, 1, 1000, "sketches rated by every participant")
    participants: int = setting(STUDY_PARTICIPANTS, 1, 100000, "participant slots")
    attention_checks: int = setting(2, 0, 10, "instructed-response items per participant")
    title: str = setting("Rating colored sketches", doc="title shown on the form")

    def __post_init__(self) -> None:
        super().__post_init__()
        if not isinstance(self.title, str) or not 0 < len(self.title) <= 200:
            raise InputError(f"title: expected 1 to 200 characters, got {self.title!r}")


_D = StudySettings


def design_study(
    methods: Mapping[str, Path | str],
    *,
    sketches: Path | str,
    out_dir: Path | str,
    samples: int = _D.samples,
    participants: int = _D.participants,
    seed: int = 0,
    attention_checks: int = _D.attention_checks,
    title: str = _D.title,
) -> dict[str, Any]:
    """Design a rating study and write ``design.json``, ``images/`` and ``index.html``.

    The paper's study [1]_ in reproducible form: every participant slot rates every
    method's output of every selected sketch on the five criteria; the sample order
    is random per slot, the method positions within a sample follow the rows of a
    Williams square [2]_ (slot ``p``, ``t``-th sample: row ``(p + t) mod rows``).

    Parameters
    ----------
    methods : dict of str -> path-like
        Method name -> directory of its outputs (file stems = sketch stems), in the
        order the report lists them.
    sketches : path-like
        Directory of the input sketches.
    out_dir : path-like
        The study directory (created; must be empty or not exist).
    samples : int, optional
        Number of sketches to use, drawn at random from those every method has
        (:class:`StudySettings`, like the paper's study).
    participants : int, optional
        Number of participant slots with a fixed order each. Counterbalancing is
        exact when it is a multiple of the Williams square's row count.
    seed : int, optional
        Seed of the design's random choices (sample selection, sample orders,
        attention checks). The names a participant sees, the method labels of the
        Williams square and the completion secret are drawn from :mod:`secrets`
        instead, so the public form does not reveal them.
    attention_checks : int, optional
        Number of instructed-response items spread over the sequence.
    title : str, optional
        Title shown on the form.

    Returns
    -------
    design : dict
        The design as written to ``design.json``: ``study_id``, ``methods``,
        ``samples``, ``items`` (the unblinding key: item id -> sample, method,
        image), ``criteria``, ``counterbalancing``, ``attention_checks``,
        ``participants`` (one page sequence per slot), ``consent``,
        ``instructions``, ``completion_secret`` (the key of :func:`completion_code`).

    Raises
    ------
    InputError
        Invalid settings, a non-empty ``out_dir``, or fewer paired sketches than
        ``samples``.

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison".
    .. [2] E. J. Williams, "Experimental designs balanced for the estimation of
       residual effects of treatments", Australian Journal of Scientific Research,
       Series A 2(2), 149-168, 1949.

    Examples
    --------
    >>> import tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> sketches, methods = example_inputs(tmp.name)
    >>> design = design_study(methods, sketches=sketches, out_dir=Path(tmp.name) / "study",
    ...                       samples=2, participants=4, attention_checks=1)
    >>> sorted(p.name for p in (Path(tmp.name) / "study").iterdir())
    ['design.json', 'images', 'index.html']
    >>> design["counterbalancing"]["square"]
    [[0, 1], [1, 0]]
    >>> seq = design["participants"][0]["sequence"]  # slot 0: rows 0, 1 of the square
    >>> symbol = {m: k for k, m in enumerate(design["counterbalancing"]["labels"])}
    >>> [symbol[design["items"][e["item"]]["method"]] if "item" in e else e["check"]
    ...  for e in seq]
    [0, 1, 'ac1', 1, 0]
    >>> tmp.cleanup()
    """
    cfg = StudySettings(samples=samples, participants=participants,
                        attention_checks=attention_checks, title=title)
    samples, participants, attention_checks = cfg.samples, cfg.participants, cfg.attention_checks
    seed = check_seed(seed)
    out = Path(out_dir)
    if out.exists() and any(out.iterdir()):
        raise InputError(f"-o: {out} exists and is not empty")
    pairs = pair_outputs(sketches, methods)
    if len(pairs) < samples:
        raise InputError(
            f"samples: {samples} requested, but only {len(pairs)} sketches have an output "
            "from every method"
        )
    ss = np.random.SeedSequence(int(seed))
    sel_ss, _, order_ss, check_ss = ss.spawn(4)  # the second (names) is secrets' now
    stems = sorted(pairs)
    chosen = sorted(np.random.default_rng(sel_ss).choice(len(stems), samples, replace=False))
    chosen = [stems[i] for i in chosen]
    method_names = list(methods)
    # which method each symbol of the Williams square stands for: secret, or a participant
    # who knows the square (public code), the slot and the method order would unblind
    labels = list(method_names)
    secrets.SystemRandom().shuffle(labels)

    sample_recs, items = _place_images(out, chosen, pairs, method_names)
    square = williams_square(len(method_names))
    checks = _attention_checks(check_ss, int(attention_checks))
    n_rating_pages = samples * len(method_names)
    slots = _slots(square, order_ss.spawn(participants), sample_recs, labels, checks,
                   n_rating_pages=n_rating_pages)

    study_id = "st-" + _token(8)
    n_pages = n_rating_pages + len(checks)
    design = {
        "format": "texsketch-study/1",
        "study_id": study_id,
        "title": cfg.title,
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "seed": int(seed),
        "methods": method_names,
        "samples": sample_recs,
        "items": items,
        "criteria": [
            {"key": c.key, "label": c.label, "question": c.question, "definition": c.definition}
            for c in CRITERIA
        ],
        "scale_labels": {str(k): v for k, v in SCALE_LABELS.items()},
        "counterbalancing": {
            "kind": "williams",
            "square": square.tolist(),
            "rule": "participant slot p, t-th sample: row (p + t) mod rows",
            "labels": labels,  # symbol k of the square is method labels[k]
        },
        "attention_checks": checks,
        "participants": slots,
        "consent": CONSENT.format(n_items=n_rating_pages, minutes=max(1, round(n_pages * 0.5))),
        "instructions": INSTRUCTIONS,
        "completion_secret": secrets.token_hex(32),
    }
    write_text(out / DESIGN_FILE, json.dumps(design, indent=1))
    write_form(design, out / FORM_FILE)
    return design


def _place_images(
    out: Path, chosen: list[str], pairs: Mapping[str, Any], method_names: list[str]
) -> tuple[list[dict[str, Any]], dict[str, dict[str, str]]]:
    """Copy each chosen sketch and its methods' outputs to ``out/images`` under names
    nobody can predict; returns the sample records and the items (the unblinding key).
    """
    (out / IMAGE_DIR).mkdir(parents=True, exist_ok=True)
    used: set[str] = set()

    def place(src: Path) -> str:
        while True:
            tok = _token()
            if tok not in used:
                used.add(tok)
                break
        rel = f"{IMAGE_DIR}/{tok}{src.suffix.lower()}"
        shutil.copyfile(src, out / rel)
        return rel

    sample_recs: list[dict[str, Any]] = []
    items: dict[str, dict[str, str]] = {}
    for stem in chosen:
        rec: dict[str, Any] = {"name": stem, "sketch": place(pairs[stem]["sketch"]), "items": {}}
        for m in method_names:
            iid = "i" + _token(10)
            items[iid] = {"sample": stem, "method": m, "image": place(pairs[stem]["outputs"][m])}
            rec["items"][m] = iid
        sample_recs.append(rec)
    return sample_recs, items


def _attention_checks(seq: np.random.SeedSequence, n: int) -> list[dict[str, Any]]:
    """``n`` instructed-response items, each asking for a drawn scale value."""
    rng = np.random.default_rng(seq)
    checks = []
    for k in range(n):
        expected = int(rng.integers(1, 6))
        checks.append(
            {
                "id": f"ac{k + 1}",
                "expected": expected,
                "instruction": (
                    "This question checks that instructions are read. Please select "
                    f"'{SCALE_LABELS[expected]}' ({expected}) here, whatever the images look like."
                ),
            }
        )
    return checks


def _slots(square: np.ndarray, orders: list[np.random.SeedSequence],
           sample_recs: list[dict[str, Any]], labels: list[str],
           checks: list[dict[str, Any]], *, n_rating_pages: int) -> list[dict[str, Any]]:
    """Every participant slot's page sequence: its own sample order (one seed sequence a
    slot), the methods of its ``t``-th sample in row ``(p + t) mod rows`` of the Williams
    square, the attention checks spread evenly (never first or last).
    """
    slots = []
    for p, order in enumerate(orders):
        sample_order = np.random.default_rng(order).permutation(len(sample_recs))
        seq = []
        for t, si in enumerate(sample_order):
            row = square[(p + t) % len(square)]
            rec = sample_recs[si]
            for pos, mi in enumerate(row, start=1):
                seq.append({"item": rec["items"][labels[mi]], "position": pos})
        for k, chk in reversed(list(enumerate(checks))):
            at = round(n_rating_pages * (k + 1) / (len(checks) + 1))
            seq.insert(at, {"check": chk["id"]})
        slots.append({"slot": p, "sequence": seq})
    return slots


def example_study(root: Path | str, *, samples: int = 2, participants: int = 2,
                  attention_checks: int = 1, seed: int = 0) -> tuple[Path, dict[str, Any]]:
    """A tiny study to try the form and the collector on: ``root/study``.

    :func:`design_study` over :func:`example_inputs` (two methods, three sketches,
    written to ``root``).

    Parameters
    ----------
    root : path-like
        Directory for the inputs and the study (created; ``root/study`` must not
        exist or be empty).
    samples : int, optional
        Sketches per participant (at most 3).
    participants : int, optional
        Participant slots.
    attention_checks : int, optional
        Instructed-response items per participant.
    seed : int, optional
        Seed of the design.

    Returns
    -------
    study_dir : Path
        ``root/study``, ready for ``study serve``.
    design : dict
        The design, as :func:`design_study` returns it.

    Examples
    --------
    >>> import tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> study_dir, design = example_study(tmp.name)
    >>> study_dir.name, design["methods"], len(design["participants"][0]["sequence"])
    ('study', ['Ours', 'Other'], 5)
    >>> tmp.cleanup()
    """
    sketches, methods = example_inputs(root)
    study_dir = Path(root) / "study"
    design = design_study(methods, sketches=sketches, out_dir=study_dir, samples=samples,
                          participants=participants, attention_checks=attention_checks,
                          seed=seed)
    return study_dir, design


def load_design(study_dir: Path | str) -> dict[str, Any]:
    """Read ``design.json`` from a study directory.

    Parameters
    ----------
    study_dir : path-like
        A directory written by :func:`design_study`.

    Returns
    -------
    design : dict
        The design, as :func:`design_study` returned it.

    Raises
    ------
    InputError
        No ``design.json``, not JSON, or not a texsketch study design.

    Examples
    --------
    >>> import tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> study_dir, made = example_study(tmp.name)
    >>> load_design(study_dir) == made
    True
    >>> load_design(tmp.name)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: STUDY_DIR: .../design.json not found (run `study design` first)
    >>> tmp.cleanup()
    """
    path = Path(study_dir) / DESIGN_FILE
    if not path.is_file():
        raise InputError(f"STUDY_DIR: {path} not found (run `study design` first)")
    try:
        design = json.loads(path.read_text("utf-8"))
    except json.JSONDecodeError as e:
        raise InputError(f"STUDY_DIR: {path} is not valid JSON ({e.msg})") from None
    if design.get("format") != "texsketch-study/1":
        raise InputError(f"STUDY_DIR: {path} is not a texsketch study design")
    return design
