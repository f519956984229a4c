"""Response collection: a small HTTP collector over SQLite, and the tidy CSV export.

``make_server(study_dir)`` serves exactly the form (``/`` and ``/index.html``) and
the study's images (``/images/<name>``); nothing else in STUDY_DIR (in particular
not ``design.json``, which holds the unblinding key, nor the database) and never
anything outside it. It answers ``GET /api/ping``, ``GET /api/slot?participant=``
(assigns participant slots in arrival order, so counterbalancing follows the real
participants) and ``POST /api/submit``: the body must be JSON of at most
``max_bytes``; it is validated against the design (study id, every item of the
participant's slot rated on every criterion exactly once, integer ratings 1-5,
numeric response times, every attention check answered, the slot the participant was
assigned) and stored as one row per rating in ``responses.sqlite`` (WAL mode) in a
single transaction; the reply carries the participant's completion code (an HMAC of
the participant id with a secret the form does not contain,
:func:`study.design.completion_code`). A participant who submits again gets ``200 {"status":
"duplicate"}`` and nothing changes (idempotent per participant and item).

Participant ids must match ``[A-Za-z0-9_.:@-]{1,128}`` as a whole. Malformed bodies
(wrong types, over-long numbers, deep nesting) get a 400, never a dropped
connection. One thread reads every connection's request (head and body) without
blocking, with deadlines: the first byte within :data:`FIRST_BYTE_TIMEOUT` seconds, no
gap longer than :data:`IDLE_TIMEOUT`, the whole request within :data:`REQUEST_TIMEOUT`
seconds (more for a large body) and at most :data:`MAX_PENDING` such connections (the
oldest dropped first); only complete requests reach the :data:`MAX_CONNECTIONS` worker
threads, so slow or silent clients (slowloris) cannot delay anyone else. A connection
lives at most :data:`CONNECTION_LIFETIME` seconds; clients that hang up are not logged.

The collector runs the paper's kind of study [1]_ on a machine the experimenter
controls; only the standard library is used.

References
----------
.. [1] TexSketch, §4 "Results and Comparison": 40 participants, 15 sketches, three
   methods, five criteria rated 1-5.
"""

from __future__ import annotations

import csv
import io
import json
import re
import selectors
import socket
import sqlite3
import sys
import threading
import time
import urllib.parse
from collections.abc import Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor
from datetime import UTC, datetime
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

from texsketch.errors import InputError
from texsketch.io import atomic_path

from .design import FORM_FILE, IMAGE_DIR, completion_code, load_design

__all__ = [
    "DB_FILE",
    "EXPORT_COLUMNS",
    "MAX_BODY_BYTES",
    "ResponseStore",
    "StudyServer",
    "SubmissionError",
    "participant_id",
    "validate_submission",
    "make_server",
    "serve",
    "export_responses",
]

DB_FILE = "responses.sqlite"
MAX_BODY_BYTES = 1_000_000
EXPORT_COLUMNS = (
    "participant",
    "sample",
    "method",
    "criterion",
    "rating",
    "rt",
    "position",
    "timestamp",
    "trial",
    "attention_ok",
    "source",
    "completion_code",
)
#: Participant ids: 1-128 of these characters, the whole string (``fullmatch``: a
#: trailing newline does not pass, so ``p-1`` and ``p-1\n`` cannot count twice).
_ID = re.compile(r"[A-Za-z0-9_.:@-]{1,128}")
#: Requests handled at once (worker threads); only complete requests reach them.
MAX_CONNECTIONS = 64
#: Seconds a connection may stay idle (each socket read or write), and its whole life.
IDLE_TIMEOUT = 10.0
CONNECTION_LIFETIME = 60.0
#: Seconds a new connection may take to send its first byte, and its whole request head
#: and body (plus one second per :data:`MIN_BODY_RATE` bytes of the body).
FIRST_BYTE_TIMEOUT = 2.0
REQUEST_TIMEOUT = 10.0
MIN_BODY_RATE = 64 << 10
#: Connections still sending their request, at most (the oldest is dropped first).
MAX_PENDING = 1024
#: Largest request head (request line and headers), bytes.
MAX_HEAD_BYTES = 32 << 10
#: Slot reservations kept in memory (oldest dropped first) for ids not yet submitted.
MAX_RESERVATIONS = 100_000
_MAX_RT_MS = 86_400_000
_CONTENT_TYPES = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg",
                  ".webp": "image/webp", ".gif": "image/gif"}

SCHEMA = """
CREATE TABLE IF NOT EXISTS submissions (
    participant TEXT PRIMARY KEY, slot INTEGER NOT NULL, prolific_pid TEXT,
    prolific_study_id TEXT, session_id TEXT, started TEXT, finished TEXT,
    received TEXT NOT NULL, attention_ok INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS ratings (
    participant TEXT NOT NULL, item TEXT NOT NULL, sample TEXT NOT NULL, method TEXT NOT NULL,
    criterion TEXT NOT NULL, rating INTEGER NOT NULL CHECK (rating BETWEEN 1 AND 5),
    rt_ms REAL NOT NULL, position INTEGER NOT NULL, trial INTEGER, timestamp TEXT,
    PRIMARY KEY (participant, item, criterion));
CREATE TABLE IF NOT EXISTS attention (
    participant TEXT NOT NULL, check_id TEXT NOT NULL, response INTEGER NOT NULL,
    expected INTEGER NOT NULL, rt_ms REAL, timestamp TEXT, PRIMARY KEY (participant, check_id));
CREATE TABLE IF NOT EXISTS slots (
    participant TEXT PRIMARY KEY, slot INTEGER NOT NULL, assigned TEXT NOT NULL);
"""


class SubmissionError(ValueError):
    """A submission the collector refuses; ``status`` is the HTTP status (4xx).

    Parameters
    ----------
    message : str
        The one-line reason, sent to the client as ``{"error": message}``.
    status : int, optional
        The HTTP status: 400 for a wrong shape, 422 for wrong content, 409 for a
        slot other than the assigned one.
    """

    def __init__(self, message: str, status: int = 422) -> None:
        super().__init__(message)
        self.status = status


def _short(v: object) -> str:
    """A short, safe repr for messages (no huge or deeply nested values)."""
    if isinstance(v, (list, dict)):
        return f"a JSON {'list' if isinstance(v, list) else 'object'}"
    try:
        r = repr(v)
    except (ValueError, RecursionError):
        return type(v).__name__
    return r if len(r) <= 40 else r[:39] + "…"


def _int(v: object, what: str, lo: int, hi: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise SubmissionError(f"{what}: expected an integer in {lo}..{hi}, got {_short(v)}")
    return v


def _num(v: object, what: str, lo: float, hi: float) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not lo <= v <= hi:
        raise SubmissionError(f"{what}: expected a number in {lo}..{hi}, got {_short(v)}")
    return float(v)


def _str(v: object, what: str, *, pattern: re.Pattern[str] | None = None, max_len: int = 128,
         optional: bool = False) -> str:
    if v is None and optional:
        return ""
    if not isinstance(v, str) or len(v) > max_len:
        raise SubmissionError(f"{what}: expected a string of at most {max_len} characters",
                              400 if not isinstance(v, str) else 422)
    if pattern is not None and not (optional and v == "") and not pattern.fullmatch(v):
        raise SubmissionError(f"{what}: {v[:40]!r} has characters outside [A-Za-z0-9_.:@-]")
    return v


def _timestamp(v: object, what: str) -> str:
    """An ISO 8601 date and time (as the form's ``toISOString()`` writes), or empty."""
    text = _str(v, what, max_len=40, optional=True)
    if text:
        try:
            datetime.fromisoformat(text)
        except ValueError:
            raise SubmissionError(f"{what}: {text[:40]!r} is not an ISO 8601 timestamp") from None
    return text


def _cell(v: object) -> object:
    """A CSV cell a spreadsheet will not run: text starting ``= + - @``, tab or CR gets a
    leading ``'`` (the OWASP CSV-injection rule); numbers pass unchanged.
    """
    if isinstance(v, str) and v[:1] in ("=", "+", "-", "@", "\t", "\r"):
        return "'" + v
    return v


def participant_id(v: object) -> str | None:
    r"""The participant id if ``v`` is a valid one (the whole string), else None.

    Parameters
    ----------
    v : object
        A candidate id, e.g. the ``participant`` URL parameter.

    Returns
    -------
    str or None
        ``v`` if it is a string of 1-128 characters of ``[A-Za-z0-9_.:@-]``.

    Examples
    --------
    >>> participant_id("p-1"), participant_id("p-1\n"), participant_id(7)
    ('p-1', None, None)
    """
    return v if isinstance(v, str) and _ID.fullmatch(v) else None


def validate_submission(sub: object, design: dict[str, Any]) -> dict[str, Any]:
    """Check a decoded submission against the design; returns a normalised copy.

    Parameters
    ----------
    sub : object
        The decoded JSON body the form posts (or :func:`export_responses` rebuilds
        from a downloaded CSV): ``study_id, participant, slot, ratings`` (one per
        item of the slot and criterion: ``item, criterion, rating, rt_ms, position``,
        optionally ``trial, timestamp``) and ``attention`` (one per check:
        ``check, response``, optionally ``rt_ms, timestamp``); optional Prolific ids
        and ``started``/``finished`` times.
    design : dict
        The study's design (:func:`study.design.load_design`).

    Returns
    -------
    clean : dict
        The submission with each rating's ``sample`` and ``method`` looked up
        (unblinded), defaults filled in, and ``attention_ok`` (1 if every check was
        answered as instructed).

    Raises
    ------
    SubmissionError
        With a one-line reason and an HTTP status (400 wrong shape, 422 wrong content).

    Examples
    --------
    >>> import tempfile
    >>> from study.design import example_study
    >>> tmp = tempfile.TemporaryDirectory()
    >>> study_dir, design = example_study(tmp.name, attention_checks=0)
    >>> seq = design["participants"][0]["sequence"]  # slot 0: 2 samples x 2 methods
    >>> sub = {"study_id": design["study_id"], "participant": "p1", "slot": 0,
    ...        "attention": [], "ratings": [
    ...            {"item": e["item"], "criterion": c["key"], "rating": 4, "rt_ms": 2500,
    ...             "position": e["position"]} for e in seq for c in design["criteria"]]}
    >>> clean = validate_submission(sub, design)
    >>> len(clean["ratings"]), clean["ratings"][0]["method"] in design["methods"]
    (20, True)
    >>> clean["attention_ok"]
    1
    >>> for bad in ([], {**sub, "study_id": "st-x"}, {**sub, "ratings": sub["ratings"][1:]}):
    ...     try:
    ...         validate_submission(bad, design)
    ...     except SubmissionError as e:
    ...         print(e.status, e)  # doctest: +ELLIPSIS
    400 body: expected a JSON object
    422 study_id: expected 'st-...'
    422 ratings: expected 20 ratings (4 items x 5 criteria), got 19
    >>> tmp.cleanup()
    """
    if not isinstance(sub, dict):
        raise SubmissionError("body: expected a JSON object", 400)
    if not isinstance(sub.get("study_id"), str) or sub["study_id"] != design["study_id"]:
        raise SubmissionError(f"study_id: expected {design['study_id']!r}")
    slots = design["participants"]
    slot = _int(sub.get("slot"), "slot", 0, len(slots) - 1)
    out = {
        "participant": _str(sub.get("participant"), "participant", pattern=_ID),
        "slot": slot,
        "prolific_pid": _str(sub.get("prolific_pid", ""), "prolific_pid", optional=True),
        "prolific_study_id": _str(sub.get("prolific_study_id", ""), "prolific_study_id",
                                  optional=True),
        "session_id": _str(sub.get("session_id", ""), "session_id", optional=True),
        "started": _timestamp(sub.get("started", ""), "started"),
        "finished": _timestamp(sub.get("finished", ""), "finished"),
    }
    seq = slots[slot]["sequence"]
    positions = {e["item"]: e["position"] for e in seq if "item" in e}
    criteria = [c["key"] for c in design["criteria"]]
    ratings = sub.get("ratings")
    if not isinstance(ratings, list):
        raise SubmissionError("ratings: expected a list", 400)
    if len(ratings) != len(positions) * len(criteria):
        raise SubmissionError(
            f"ratings: expected {len(positions) * len(criteria)} ratings "
            f"({len(positions)} items x {len(criteria)} criteria), got {len(ratings)}"
        )
    seen, rows = set(), []
    items = design["items"]
    for k, r in enumerate(ratings):
        if not isinstance(r, dict):
            raise SubmissionError(f"ratings[{k}]: expected an object", 400)
        item = r.get("item")
        if not isinstance(item, str) or item not in positions:
            raise SubmissionError(f"ratings[{k}].item: {str(item)[:40]!r} is not an item of "
                                  f"slot {slot}")
        crit = r.get("criterion")
        if not isinstance(crit, str) or crit not in criteria:
            raise SubmissionError(f"ratings[{k}].criterion: unknown criterion {str(crit)[:40]!r}")
        if (item, crit) in seen:
            raise SubmissionError(f"ratings[{k}]: {item}/{crit} rated twice")
        seen.add((item, crit))
        pos = _int(r.get("position"), f"ratings[{k}].position", 1, 1000)
        if pos != positions[item]:
            raise SubmissionError(f"ratings[{k}].position: expected {positions[item]}, got {pos}")
        rows.append({
            "item": item,
            "sample": items[item]["sample"],
            "method": items[item]["method"],
            "criterion": crit,
            "rating": _int(r.get("rating"), f"ratings[{k}].rating", 1, 5),
            "rt_ms": _num(r.get("rt_ms"), f"ratings[{k}].rt_ms", 0, _MAX_RT_MS),
            "position": pos,
            "trial": _int(r.get("trial", 0), f"ratings[{k}].trial", 0, 100_000),
            "timestamp": _timestamp(r.get("timestamp", ""), f"ratings[{k}].timestamp"),
        })
    out["ratings"] = rows
    expected = {c["id"]: c["expected"] for c in design["attention_checks"]}
    att = sub.get("attention", [])
    if not isinstance(att, list):
        raise SubmissionError("attention: expected a list", 400)
    got = {}
    for k, a in enumerate(att):
        check = a.get("check") if isinstance(a, dict) else None
        if not isinstance(check, str) or check not in expected or check in got:
            raise SubmissionError(f"attention[{k}]: unknown or repeated check")
        got[a["check"]] = {
            "check_id": a["check"],
            "response": _int(a.get("response"), f"attention[{k}].response", 1, 5),
            "expected": expected[a["check"]],
            "rt_ms": _num(a.get("rt_ms", 0), f"attention[{k}].rt_ms", 0, _MAX_RT_MS),
            "timestamp": _timestamp(a.get("timestamp", ""), f"attention[{k}].timestamp"),
        }
    if set(got) != set(expected):
        raise SubmissionError(f"attention: expected answers to {sorted(expected)}")
    out["attention"] = list(got.values())
    out["attention_ok"] = int(all(a["response"] == a["expected"] for a in got.values()))
    return out


class ResponseStore:
    """The study's SQLite database (WAL mode), safe to share between threads.

    Parameters
    ----------
    path : path-like
        The database file (created with the schema if new; usually
        ``STUDY_DIR/responses.sqlite``, :data:`DB_FILE`).

    Examples
    --------
    >>> import tempfile
    >>> from study.design import example_study
    >>> tmp = tempfile.TemporaryDirectory()
    >>> study_dir, design = example_study(tmp.name, attention_checks=0)
    >>> seq = design["participants"][0]["sequence"]  # slot 0: 2 samples x 2 methods
    >>> sub = {"study_id": design["study_id"], "participant": "p1", "slot": 0,
    ...        "attention": [], "ratings": [
    ...            {"item": e["item"], "criterion": c["key"], "rating": 4, "rt_ms": 2500,
    ...             "position": e["position"]} for e in seq for c in design["criteria"]]}
    >>> store = ResponseStore(Path(tmp.name) / "responses.sqlite")
    >>> store.slot_for("p1", 2), store.slot_for("p2", 2), store.slot_for("p1", 2)
    (0, 1, 0)
    >>> clean = validate_submission(sub, design)
    >>> store.store(clean), store.store(clean)
    ('stored', 'duplicate')
    >>> store.rows("SELECT method, COUNT(*) FROM ratings GROUP BY method")
    [('Other', 10), ('Ours', 10)]
    >>> store.close()
    >>> tmp.cleanup()
    """

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path)
        self._lock = threading.Lock()
        self._reserved: dict[str, int] = {}  # insertion-ordered: oldest first
        self._con = sqlite3.connect(self.path, check_same_thread=False, timeout=30)
        self._con.execute("PRAGMA journal_mode=WAL")
        self._con.execute("PRAGMA synchronous=NORMAL")
        self._con.executescript(SCHEMA)
        self._con.commit()

    def close(self) -> None:
        """Close the database connection."""
        with self._lock:
            self._con.close()

    def store(self, sub: dict[str, Any]) -> str:
        """Store a validated submission in one transaction.

        Parameters
        ----------
        sub : dict
            A submission as :func:`validate_submission` returns it.

        Returns
        -------
        str
            ``"stored"``, or ``"duplicate"`` if the participant has submitted before
            (nothing is written).

        Raises
        ------
        SubmissionError
            (409) When the slot differs from the one the participant was assigned.
        """
        now = datetime.now(UTC).isoformat(timespec="milliseconds")
        with self._lock, self._con:
            assigned = self._assigned(sub["participant"])
            if assigned is not None and assigned != sub["slot"]:
                done = self._con.execute("SELECT 1 FROM submissions WHERE participant=?",
                                         (sub["participant"],)).fetchone()
                if done:
                    return "duplicate"
                raise SubmissionError(
                    f"slot: participant was assigned slot {assigned}, got {sub['slot']}", 409)
            cur = self._con.execute(
                "INSERT OR IGNORE INTO submissions VALUES (?,?,?,?,?,?,?,?,?)",
                (sub["participant"], sub["slot"], sub["prolific_pid"], sub["prolific_study_id"],
                 sub["session_id"], sub["started"], sub["finished"], now, sub["attention_ok"]),
            )
            if cur.rowcount == 0:
                return "duplicate"
            self._con.executemany(
                "INSERT OR IGNORE INTO ratings VALUES (?,?,?,?,?,?,?,?,?,?)",
                [(sub["participant"], r["item"], r["sample"], r["method"], r["criterion"],
                  r["rating"], r["rt_ms"], r["position"], r["trial"], r["timestamp"] or now)
                 for r in sub["ratings"]],
            )
            self._con.execute("INSERT OR IGNORE INTO slots VALUES (?,?,?)",
                              (sub["participant"], sub["slot"], now))
            self._reserved.pop(sub["participant"], None)
            self._con.executemany(
                "INSERT OR IGNORE INTO attention VALUES (?,?,?,?,?,?)",
                [(sub["participant"], a["check_id"], a["response"], a["expected"], a["rt_ms"],
                  a["timestamp"] or now) for a in sub["attention"]],
            )
        return "stored"

    def _assigned(self, participant: str) -> int | None:
        row = self._con.execute(
            "SELECT slot FROM slots WHERE participant=?", (participant,)).fetchone()
        return row[0] if row else self._reserved.get(participant)

    def slot_for(self, participant: str, n_slots: int) -> int:
        """The participant's slot: the next in arrival order, stable on repeat.

        Only a stored submission writes a row (its slot); until then the assignment is
        a reservation in memory (at most :data:`MAX_RESERVATIONS`, oldest dropped), so
        asking with made-up ids does not grow the database.

        Parameters
        ----------
        participant : str
            A valid participant id (:func:`participant_id`).
        n_slots : int
            The design's number of participant slots.

        Returns
        -------
        int
            The slot, ``0 <= slot < n_slots``: the one stored or reserved for the
            participant, else the next after every stored and reserved one.
        """
        with self._lock:
            slot = self._assigned(participant)
            if slot is not None:
                return slot
            (n,) = self._con.execute("SELECT COUNT(*) FROM slots").fetchone()
            slot = (n + len(self._reserved)) % n_slots
            self._reserved[participant] = slot
            while len(self._reserved) > MAX_RESERVATIONS:
                del self._reserved[next(iter(self._reserved))]
            return slot

    def rows(self, sql: str, args: Sequence[object] = ()) -> list[tuple[Any, ...]]:
        """Run one SQL query under the store's lock.

        Parameters
        ----------
        sql : str
            The query, with ``?`` placeholders.
        args : sequence, optional
            The placeholders' values.

        Returns
        -------
        list of tuple
            Every row of the result.
        """
        with self._lock:
            return self._con.execute(sql, args).fetchall()


class _Handler(BaseHTTPRequestHandler):
    server: StudyServer  # the server that made this handler (more than a BaseServer)
    server_version = "texsketch-study/1"
    protocol_version = "HTTP/1.1"
    timeout = IDLE_TIMEOUT  # socket timeout of every read and write (slow clients)

    def setup(self) -> None:
        """Read the request the gatekeeper already received, not the socket."""
        super().setup()
        data = self.server.take_buffer(self.connection)
        if data is not None:
            self.rfile = io.BytesIO(data)

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - quiet unless asked
        if self.server.verbose:
            super().log_message(format, *args)

    def _send(self, status: int, body: bytes, ctype: str = "application/json",
              head: bool = False) -> None:
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.end_headers()
        if not head:
            self.wfile.write(body)

    def _json(self, status: int, obj: object, head: bool = False) -> None:
        self._send(status, json.dumps(obj).encode(), head=head)

    def _static(self, head: bool = False) -> None:
        raw = urllib.parse.urlsplit(self.path).path
        path = urllib.parse.unquote(raw)
        root = self.server.study_dir
        if "\x00" in path or "\\" in path or any(p == ".." for p in path.split("/")):
            return self._json(403, {"error": "path outside the study directory"}, head)
        if path in ("/", "/" + FORM_FILE):
            target = root / FORM_FILE
        elif path.startswith(f"/{IMAGE_DIR}/") and path.count("/") == 2:
            target = root / path.lstrip("/")
        else:
            return self._json(404, {"error": "not found"}, head)
        try:
            target = target.resolve(strict=True)
            target.relative_to(root)
        except (OSError, ValueError):
            return self._json(404, {"error": "not found"}, head)
        ctype = "text/html; charset=utf-8" if target.suffix == ".html" else \
            _CONTENT_TYPES.get(target.suffix.lower())
        if ctype is None or not target.is_file():
            return self._json(404, {"error": "not found"}, head)
        self._send(200, target.read_bytes(), ctype, head=head)

    def do_HEAD(self) -> None:  # noqa: N802
        self._static(head=True)

    def do_GET(self) -> None:  # noqa: N802
        url = urllib.parse.urlsplit(self.path)
        if url.path == "/api/ping":
            return self._json(200, {"collector": True, "study_id": self.server.design["study_id"]})
        if url.path == "/api/slot":
            q = urllib.parse.parse_qs(url.query)
            pid = participant_id(q.get("participant", [""])[0])
            if pid is None:
                return self._json(400, {"error": "participant: missing or invalid"})
            n = len(self.server.design["participants"])
            return self._json(200, {"slot": self.server.store.slot_for(pid, n)})
        return self._static()

    def do_POST(self) -> None:  # noqa: N802
        if urllib.parse.urlsplit(self.path).path != "/api/submit":
            self.close_connection = True
            return self._json(404, {"error": "not found"})
        length = self.headers.get("Content-Length")
        if length is None or not length.isdigit():
            self.close_connection = True
            return self._json(411, {"error": "Content-Length required"})
        size = int(length)
        if size > self.server.max_bytes:
            self.close_connection = True  # do not read the oversized body
            return self._json(413, {"error": f"body larger than {self.server.max_bytes} bytes"})
        body = self.rfile.read(size)
        ctype = (self.headers.get("Content-Type") or "").split(";")[0].strip().lower()
        if ctype != "application/json":
            return self._json(415, {"error": "Content-Type must be application/json"})
        try:
            sub = json.loads(body.decode("utf-8"))
        except (UnicodeDecodeError, ValueError) as e:  # also over-long integers
            return self._json(400, {"error": f"body is not valid JSON: {str(e)[:200]}"})
        except RecursionError:
            return self._json(400, {"error": "body is not valid JSON: nested too deeply"})
        try:
            clean = validate_submission(sub, self.server.design)
            status = self.server.store.store(clean)
        except SubmissionError as e:
            return self._json(e.status, {"error": str(e)})
        except (TypeError, ValueError, KeyError, AttributeError, RecursionError) as e:
            self.log_error("malformed submission: %s", type(e).__name__)
            return self._json(400, {"error": "malformed submission"})
        # a completion code is handed out only here, after an accepted submission
        code = completion_code(self.server.design, clean["participant"])
        self._json(200, {"status": status, "participant": clean["participant"],
                         "completion_code": code})


_CONTENT_LENGTH = re.compile(rb"^content-length:[ \t]*(\d{1,12})[ \t]*\r?$", re.I | re.M)


class _Pending:
    """A connection whose request is still arriving, and its deadlines."""

    def __init__(self, addr: Any, accepted: float, now: float, idle: float,
                 server: StudyServer) -> None:
        self.addr, self.accepted, self.last, self.idle = addr, accepted, now, idle
        self.data = bytearray()
        self.need: int | None = None  # total bytes of head + body, once the head is in
        self.limit = min(server.request_timeout, server.connection_lifetime)
        self.first = min(server.first_byte_timeout, idle)
        self.max_bytes = server.max_bytes
        self.too_big = False

    def deadline(self) -> float:
        """When the connection is dropped if its request is not complete by then."""
        if not self.data:
            return self.accepted + self.first
        return min(self.last + self.idle, self.accepted + self.limit)

    def feed(self, chunk: bytes, now: float) -> bool:
        """Add received bytes; True once the request (head, and body if any) is complete."""
        self.data += chunk
        self.last = now
        if self.need is None:
            end = self.data.find(b"\r\n\r\n")
            if end < 0:
                self.too_big = len(self.data) > MAX_HEAD_BYTES
                return False
            head = bytes(self.data[:end])
            m = _CONTENT_LENGTH.search(head)
            size = int(m.group(1)) if m else 0
            if size > self.max_bytes:  # the handler answers 413 without the body
                size = 0
            self.need = end + 4 + size
            self.limit += size / MIN_BODY_RATE
        return len(self.data) >= self.need


def _connection(request: socket.socket | tuple[bytes, socket.socket]) -> socket.socket:
    """The socket of a ``socketserver`` request (TCP: the request itself)."""
    return request if isinstance(request, socket.socket) else request[1]


class StudyServer(ThreadingHTTPServer):
    """The collector; ``serve_forever()`` runs it, ``close()`` stops it and the database.

    :func:`make_server` makes one (with a one-line error if the port is taken).

    Parameters
    ----------
    study_dir : path-like
        The study directory (:func:`study.design.design_study`); its
        ``responses.sqlite`` is created or reused.
    host : str, optional
        Address to bind.
    port : int, optional
        Port to bind (0: any free port; :attr:`url` tells which).
    max_bytes : int, optional
        Largest request body accepted (larger ones get a 413 unread).
    verbose : bool, optional
        Log every request to stderr.
    """

    daemon_threads = True
    request_queue_size = 1024
    max_connections = MAX_CONNECTIONS
    connection_lifetime = CONNECTION_LIFETIME
    first_byte_timeout = FIRST_BYTE_TIMEOUT
    request_timeout = REQUEST_TIMEOUT
    max_pending = MAX_PENDING

    def __init__(self, study_dir: Path | str, host: str = "127.0.0.1", port: int = 8000, *,
                 max_bytes: int = MAX_BODY_BYTES, verbose: bool = False) -> None:
        self.study_dir = Path(study_dir).resolve()
        self.design = load_design(self.study_dir)
        self.max_bytes = int(max_bytes)
        self.verbose = verbose
        self.store = ResponseStore(self.study_dir / DB_FILE)
        self._open: dict[socket.socket, float] = {}  # socket -> time it was accepted
        self._open_lock = threading.Lock()
        self._buffers: dict[socket.socket, bytes] = {}  # complete requests, for the handler
        self._pending: dict[socket.socket, _Pending] = {}  # insertion order: oldest first
        self._incoming: list[tuple[socket.socket, Any]] = []
        self._incoming_lock = threading.Lock()
        self._selector = selectors.DefaultSelector()
        self._wake_r, self._wake_w = socket.socketpair()
        self._wake_r.setblocking(False)
        self._selector.register(self._wake_r, selectors.EVENT_READ)
        self._closing = threading.Event()
        self._workers = ThreadPoolExecutor(self.max_connections, "collector")
        self._gate = threading.Thread(target=self._gatekeeper, daemon=True,
                                      name="collector-gatekeeper")
        super().__init__((host, int(port)), _Handler)
        threading.Thread(target=self._reap, daemon=True, name="collector-reaper").start()
        self._gate.start()

    def _reap(self) -> None:
        """One thread closes every connection older than :attr:`connection_lifetime`."""
        while not self._closing.is_set():
            time.sleep(min(0.5, self.connection_lifetime / 4))
            now = time.monotonic()
            with self._open_lock:
                old = [s for s, t in self._open.items() if now - t > self.connection_lifetime]
            for s in old:
                try:
                    s.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass

    def process_request(self, request: socket.socket | tuple[bytes, socket.socket],
                        client_address: Any) -> None:
        """Hand a new connection to the gatekeeper, which reads its request.

        Parameters
        ----------
        request : socket.socket
            The accepted connection (``socketserver``'s type allows a UDP pair too).
        client_address : tuple
            The peer's address.
        """
        with self._incoming_lock:
            self._incoming.append((_connection(request), client_address))
        try:
            self._wake_w.send(b"\0")
        except OSError:  # the wake-up pipe is full: the gatekeeper is awake anyway
            pass

    def take_buffer(self, conn: socket.socket) -> bytes | None:
        """The request bytes the gatekeeper read from ``conn`` (once), or None.

        Parameters
        ----------
        conn : socket.socket
            A connection a handler is about to serve.

        Returns
        -------
        bytes or None
            The request head and body.
        """
        with self._open_lock:
            return self._buffers.pop(conn, None)

    def _gatekeeper(self) -> None:
        """Read every connection's request without blocking; dispatch complete ones."""
        idle = float(self.RequestHandlerClass.timeout or IDLE_TIMEOUT)  # type: ignore[attr-defined]
        while not self._closing.is_set():
            with self._incoming_lock:
                new, self._incoming = self._incoming, []
            now = time.monotonic()
            for conn, addr in new:
                conn.setblocking(False)
                self._pending[conn] = _Pending(addr, now, now, idle, self)
                self._selector.register(conn, selectors.EVENT_READ)
                while len(self._pending) > self.max_pending:  # drop the oldest
                    self._drop(next(iter(self._pending)))
            deadline = min((p.deadline() for p in self._pending.values()), default=now + 1)
            for key, _ in self._selector.select(max(0.01, min(1.0, deadline - now))):
                if key.fileobj is self._wake_r:
                    try:
                        while self._wake_r.recv(4096):
                            pass
                    except OSError:
                        pass
                    continue
                sock = key.fileobj
                pend = self._pending.get(sock) if isinstance(sock, socket.socket) else None
                if pend is None or not isinstance(sock, socket.socket):
                    continue
                try:
                    chunk = sock.recv(65536)
                except (BlockingIOError, InterruptedError):
                    continue
                except OSError:
                    chunk = b""
                if not chunk:  # the client hung up
                    self._drop(sock)
                    continue
                if pend.feed(chunk, time.monotonic()):
                    self._dispatch(sock, pend)
                elif pend.too_big:
                    self._drop(sock, reply=b"431 Request Header Fields Too Large")
            now = time.monotonic()
            for conn in [c for c, p in self._pending.items() if p.deadline() <= now]:
                self._drop(conn, reply=b"408 Request Timeout" if self._pending[conn].data else b"")

    def _drop(self, conn: socket.socket, *, reply: bytes = b"") -> None:
        self._pending.pop(conn, None)
        try:
            self._selector.unregister(conn)
        except (KeyError, ValueError):
            pass
        if reply:
            try:  # a client that started a request learns why; a silent one gets nothing
                conn.send(b"HTTP/1.1 " + reply + b"\r\nContent-Length: 0\r\n"
                          b"Connection: close\r\n\r\n")
            except OSError:
                pass
        self.shutdown_request(conn)

    def _dispatch(self, conn: socket.socket, pend: _Pending) -> None:
        self._pending.pop(conn, None)
        self._selector.unregister(conn)
        conn.setblocking(True)
        with self._open_lock:
            self._buffers[conn] = bytes(pend.data)
        try:
            self._workers.submit(self.process_request_thread, conn, pend.addr)
        except RuntimeError:  # shutting down
            self.shutdown_request(conn)

    def process_request_thread(self, request: socket.socket | tuple[bytes, socket.socket],
                               client_address: Any) -> None:
        """Serve one complete request in a worker, for at most :attr:`connection_lifetime`.

        Parameters
        ----------
        request : socket.socket
            The connection, whose request the gatekeeper has read.
        client_address : tuple
            The peer's address.
        """
        conn = _connection(request)
        with self._open_lock:
            self._open[conn] = time.monotonic()
        try:
            super().process_request_thread(request, client_address)
        finally:
            with self._open_lock:
                self._open.pop(conn, None)
                self._buffers.pop(conn, None)

    def handle_error(self, request: socket.socket | tuple[bytes, socket.socket],
                     client_address: Any) -> None:
        """A client that hung up or stalled is not an error; anything else is one line.

        Parameters
        ----------
        request : socket.socket
            The connection.
        client_address : tuple
            The peer's address.
        """
        err = sys.exc_info()[1]
        if isinstance(err, ConnectionError | TimeoutError):
            return
        print(f"collector: error serving {client_address[0]}: {type(err).__name__}: {err}",
              file=sys.stderr)

    def server_close(self) -> None:
        """Close the listening socket, the waiting connections and the workers."""
        super().server_close()
        self._closing.set()
        try:
            self._wake_w.send(b"\0")
        except OSError:
            pass
        if self._gate.is_alive():
            self._gate.join(5)
        for conn in list(self._pending):
            self._drop(conn)
        self._workers.shutdown(wait=False, cancel_futures=True)
        with self._incoming_lock, self._open_lock:  # accepted or read, never served
            left = [c for c, _ in self._incoming] + list(self._buffers)
            self._incoming, self._buffers = [], {}
        for conn in left:
            self.shutdown_request(conn)
        self._selector.close()
        self._wake_r.close()
        self._wake_w.close()

    @property
    def url(self) -> str:
        """The address the form is served at, ``http://HOST:PORT/``."""
        host, port = self.server_address[:2]
        if isinstance(host, bytes):  # AF_UNIX only; a TCP address is a str
            host = host.decode()
        return f"http://{host}:{port}/"

    def close(self) -> None:
        """Stop :meth:`serve_forever` (it must be running), the socket and the database."""
        self.shutdown()
        self.server_close()
        self.store.close()


def make_server(study_dir: Path | str, *, host: str = "127.0.0.1", port: int = 8000,
                max_bytes: int = MAX_BODY_BYTES, verbose: bool = False) -> StudyServer:
    """A collector bound to ``host:port`` (``port=0``: any free port), not yet running.

    Parameters
    ----------
    study_dir : path-like
        The study directory (:func:`study.design.design_study`).
    host : str, optional
        Address to bind (the default serves this machine only).
    port : int, optional
        Port to bind; 0 picks a free one.
    max_bytes : int, optional
        Largest request body accepted.
    verbose : bool, optional
        Log every request to stderr.

    Returns
    -------
    StudyServer
        Bound, not serving: run ``serve_forever()`` (e.g. in a thread), stop with
        ``close()``.

    Raises
    ------
    InputError
        No design in ``study_dir``, or the address cannot be bound.

    Examples
    --------
    >>> import json, threading, urllib.request
    >>> import tempfile
    >>> from study.design import example_study
    >>> tmp = tempfile.TemporaryDirectory()
    >>> study_dir, design = example_study(tmp.name, attention_checks=0)
    >>> srv = make_server(study_dir, port=0)
    >>> t = threading.Thread(target=srv.serve_forever, kwargs={"poll_interval": 0.05})
    >>> t.start()
    >>> with urllib.request.urlopen(srv.url + "api/ping") as r:
    ...     json.load(r) == {"collector": True, "study_id": design["study_id"]}
    True
    >>> urllib.request.urlopen(srv.url + "design.json")  # the unblinding key stays private
    Traceback (most recent call last):
    ...
    urllib.error.HTTPError: HTTP Error 404: Not Found
    >>> srv.close(); t.join()
    >>> tmp.cleanup()
    """
    try:
        return StudyServer(study_dir, host, port, max_bytes=max_bytes, verbose=verbose)
    except OSError as e:
        raise InputError(f"--port {port}: cannot listen on {host}:{port} ({e.strerror})") from None


def serve(study_dir: Path | str, *, host: str = "127.0.0.1", port: int = 8000,
          max_bytes: int = MAX_BODY_BYTES, verbose: bool = True) -> None:
    """Run the collector until interrupted (blocking): ``study serve``.

    Parameters
    ----------
    study_dir : path-like
        The study directory (:func:`study.design.design_study`).
    host : str, optional
        Address to bind.
    port : int, optional
        Port to bind; 0 picks a free one (printed).
    max_bytes : int, optional
        Largest request body accepted.
    verbose : bool, optional
        Log every request to stderr.

    Raises
    ------
    InputError
        No design in ``study_dir``, or the address cannot be bound.

    Examples
    --------
    ``serve("study1", port=8000)`` prints ``serving .../study1 at
    http://127.0.0.1:8000/ (Ctrl-C stops)`` and serves until Ctrl-C
    (:func:`make_server` shows a collector at work). A port in use is a one-line error:

    >>> import tempfile
    >>> from study.design import example_study
    >>> tmp = tempfile.TemporaryDirectory()
    >>> study_dir, design = example_study(tmp.name, attention_checks=0)
    >>> busy = make_server(study_dir, port=0)
    >>> serve(study_dir, port=busy.server_address[1])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: --port ...: cannot listen on 127.0.0.1:... (Address already in use)
    >>> busy.server_close(); busy.store.close()
    >>> tmp.cleanup()
    """
    srv = make_server(study_dir, host=host, port=port, max_bytes=max_bytes, verbose=verbose)
    print(f"serving {srv.study_dir} at {srv.url} (Ctrl-C stops)", flush=True)
    try:
        srv.serve_forever()
    finally:
        srv.server_close()
        srv.store.close()


def _ingest_csv(store: ResponseStore, design: dict[str, Any], path: Path) -> int:
    """Store the CSV a form downloaded when it had no collector; returns submissions stored."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except UnicodeDecodeError as e:
        raise InputError(f"--include {path}: not UTF-8 text (byte {e.start})") from None
    except csv.Error as e:  # e.g. a field over the csv module's 128 KiB limit
        raise InputError(f"--include {path}: not a readable CSV ({e})") from None
    except OSError as e:
        raise InputError(f"--include {path}: cannot read ({e.strerror or e})") from None
    by_pid: dict[str, list[dict[str, str]]] = {}
    for r in rows:
        by_pid.setdefault(r.get("participant", ""), []).append(r)
    n = 0
    for pid, rs in by_pid.items():
        try:
            first = rs[0]
            sub = {
                "study_id": first["study_id"], "participant": pid, "slot": int(first["slot"]),
                "prolific_pid": first["prolific_pid"], "prolific_study_id":
                first["prolific_study_id"], "session_id": first["session_id"],
                "ratings": [{"item": r["item"], "criterion": r["criterion"],
                             "rating": int(r["rating"]), "rt_ms": float(r["rt_ms"]),
                             "position": int(r["position"]), "trial": int(r["trial"] or 0),
                             "timestamp": r["timestamp"]}
                            for r in rs if r["criterion"] != "attention"],
                "attention": [{"check": r["item"], "response": int(r["rating"]),
                               "rt_ms": float(r["rt_ms"]), "timestamp": r["timestamp"]}
                              for r in rs if r["criterion"] == "attention"],
            }
            clean = validate_submission(sub, design)
        except (KeyError, ValueError, TypeError) as e:  # TypeError: a short row's None
            why = f"missing column {e}" if isinstance(e, KeyError) else str(e)[:200] \
                if not isinstance(e, TypeError) else "a row has fewer fields than the header"
            raise InputError(f"--include {path}: participant {pid!r}: {why}") from None
        n += store.store(clean) == "stored"
    return n


def export_responses(study_dir: Path | str, out_csv: Path | str, *,
                     include: Iterable[Path | str] = ()) -> int:
    r"""Write the stored ratings as tidy long CSV (one row per rating): ``study export``.

    Columns (:data:`EXPORT_COLUMNS`): ``participant, sample, method, criterion,
    rating, rt`` (seconds), ``position`` (the output's place among the sample's
    outputs), ``timestamp``, ``trial`` (page number), ``attention_ok`` (1 if the
    participant passed every attention check), ``source`` (``collected``) and
    ``completion_code`` (the code the collector showed the participant,
    :func:`study.design.completion_code`, to check against the one they report);
    rows sorted by participant, then methods in design order. Text cells that a
    spreadsheet would run as a formula (starting with ``= + - @``, tab or CR) get a
    leading ``'`` (the OWASP rule against CSV injection).

    Parameters
    ----------
    study_dir : path-like
        The study directory (its ``responses.sqlite`` is created if missing).
    out_csv : path-like
        The CSV to write (atomically).
    include : iterable of path-like, optional
        CSV files downloaded by the form without a collector; they are validated and
        stored first (a participant already stored is skipped).

    Returns
    -------
    int
        The number of rating rows written.

    Raises
    ------
    InputError
        No design, an ``include`` file that is missing or holds an invalid submission.

    Examples
    --------
    >>> import tempfile
    >>> from study.design import example_study
    >>> tmp = tempfile.TemporaryDirectory()
    >>> study_dir, design = example_study(tmp.name, attention_checks=0)
    >>> seq = design["participants"][0]["sequence"]  # slot 0: 2 samples x 2 methods
    >>> sub = {"study_id": design["study_id"], "participant": "p1", "slot": 0,
    ...        "attention": [], "ratings": [
    ...            {"item": e["item"], "criterion": c["key"], "rating": 4, "rt_ms": 2500,
    ...             "position": e["position"]} for e in seq for c in design["criteria"]]}
    >>> store = ResponseStore(study_dir / DB_FILE)
    >>> store.store(validate_submission(sub, design))
    'stored'
    >>> store.close()
    >>> export_responses(study_dir, Path(tmp.name) / "responses.csv")
    20
    >>> print(*(Path(tmp.name) / "responses.csv").read_text().splitlines()[:2], sep="\n")
    ... # doctest: +ELLIPSIS
    participant,sample,method,criterion,rating,rt,position,timestamp,trial,attention_ok,source,completion_code
    p1,dog,Ours,color_consistency,4,2.500,...,0,1,collected,...
    >>> tmp.cleanup()
    """
    study_dir = Path(study_dir)
    design = load_design(study_dir)
    store = ResponseStore(study_dir / DB_FILE)
    try:
        for p in include:
            if not Path(p).is_file():
                raise InputError(f"--include: {p} not found")
            _ingest_csv(store, design, Path(p))
        order = {m: i for i, m in enumerate(design["methods"])}
        rows = store.rows(
            "SELECT r.participant, r.sample, r.method, r.criterion, r.rating, r.rt_ms, "
            "r.position, r.timestamp, r.trial, s.attention_ok FROM ratings r "
            "JOIN submissions s USING (participant)")
    finally:
        store.close()
    crit_order = {c["key"]: i for i, c in enumerate(design["criteria"])}
    # methods in design order first, so their first appearance gives the report's order
    rows.sort(key=lambda r: (r[0], order[r[2]], r[1], crit_order[r[3]]))
    codes: dict[str, str] = {}
    with atomic_path(out_csv) as tmp, open(tmp, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(EXPORT_COLUMNS)
        for r in rows:
            code = codes.setdefault(r[0], completion_code(design, r[0]))
            w.writerow([_cell(r[0]), _cell(r[1]), _cell(r[2]), _cell(r[3]), r[4],
                        f"{r[5] / 1000:.3f}", r[6], _cell(r[7]), r[8], r[9], "collected", code])
    return len(rows)
