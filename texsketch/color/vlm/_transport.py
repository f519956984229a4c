"""The OpenAI-compatible chat-completions protocol over ``httpcore``, with hard bounds.

One ``POST {base_url}/chat/completions`` with a JSON body, one JSON reply: that is all
the planner needs from vLLM, Ollama, LM Studio, llama.cpp or any other server speaking
the OpenAI chat API, so it is spoken here directly instead of through the ``openai``
package (whose releases changed their HTTP stack under us; ``docs/color.md``).

Bounds that a hostile or broken server cannot get around:

- **one deadline per request**: every connect, read and write of the socket gets at most
  the time left until the deadline, so a server that drips its headers or body a byte
  at a time is cut off when the deadline passes (per-operation timeouts alone never
  trip on a drip);
- **the decoded size**: a reply announced longer than :data:`MAX_REPLY_BYTES` is never
  read; otherwise both the bytes received and the bytes they inflate to (``gzip``,
  ``deflate``, stacked as ``Content-Encoding`` lists them) are counted while they
  arrive and the reply is cut off at the cap, so a gzip bomb costs at most the cap.

Errors are :class:`StatusError` (an HTTP status other than 2xx, with the server's
message and headers), :class:`RequestTimeout`, :class:`ConnectError` and
:class:`ReplyTooLarge` (all :class:`TransportError`); a body that is not JSON raises
``ValueError`` (``json.JSONDecodeError``) or ``RecursionError`` as ``json.loads`` does.
"""

from __future__ import annotations

import json
import time
import urllib.request
import zlib
from collections.abc import Iterable, Iterator, Mapping
from typing import Any
from urllib.parse import urlsplit

from ..._optional import require
from ...errors import InputError

__all__ = [
    "ChatClient",
    "TransportError",
    "StatusError",
    "RequestTimeout",
    "ConnectError",
    "ReplyTooLarge",
    "MAX_REPLY_BYTES",
    "inflate",
]

#: Replies (HTTP bodies, received and decoded) longer than this are cut off unread: an
#: answer is < 1 KB.
MAX_REPLY_BYTES = 1 << 20

#: ``Content-Encoding`` tokens this client decodes (and so asks for), with their zlib
#: ``wbits``: gzip's header and trailer, or zlib's.
_WBITS = {"gzip": 16 + zlib.MAX_WBITS, "x-gzip": 16 + zlib.MAX_WBITS,
          "deflate": zlib.MAX_WBITS}
_PURPOSE = "method 'vlm'"


class TransportError(Exception):
    """A request that got no usable reply (the planner retries these)."""


class StatusError(TransportError):
    """The server answered with an HTTP status other than 2xx.

    Parameters
    ----------
    status_code : int
        The HTTP status.
    message : str
        The server's error message (``error.message`` of an OpenAI-style JSON error
        body), else the start of the body.
    headers : mapping of str to str
        The reply's headers, lower-case names (``retry-after`` is read from them).
    """

    def __init__(self, status_code: int, message: str, headers: Mapping[str, str]) -> None:
        super().__init__(f"Error code: {status_code} - {message}")
        self.status_code = status_code
        self.message = message
        self.headers = dict(headers)


class RequestTimeout(TransportError):
    """The request did not complete before its deadline."""


class ConnectError(TransportError):
    """The server could not be reached, or broke the connection or the protocol."""


class ReplyTooLarge(TransportError):
    """The reply (received or decoded) is longer than :data:`MAX_REPLY_BYTES`."""


class _Inflater:
    """One ``Content-Encoding`` step, inflating to at most ``limit`` bytes in all."""

    def __init__(self, encoding: str, limit: int) -> None:
        self.encoding = encoding
        self.d = zlib.decompressobj(_WBITS[encoding])
        self.left = limit
        self.first = True

    def _take(self, data: bytes) -> Iterator[bytes]:
        while True:
            # never more than one byte past the cap, however much ``data`` inflates to
            out = self.d.decompress(data, self.left + 1)
            self.left -= len(out)
            if self.left < 0:
                raise ReplyTooLarge(f"reply inflates to more than {MAX_REPLY_BYTES} bytes")
            if out:
                yield out
            data = self.d.unconsumed_tail
            if not data and not out:
                return

    def feed(self, data: bytes) -> Iterator[bytes]:
        try:
            yield from self._take(data)
        except zlib.error as e:
            if not (self.first and self.encoding == "deflate"):
                raise ValueError(f"Content-Encoding {self.encoding}: {e}") from None
            # "deflate" sent raw, without the zlib header (some servers do)
            self.d = zlib.decompressobj(-zlib.MAX_WBITS)
            yield from self._take(data)
        finally:
            self.first = False


def inflate(chunks: Iterable[bytes], encodings: Iterable[str], *,
            limit: int = MAX_REPLY_BYTES) -> bytes:
    """Decode a body sent with ``Content-Encoding: encodings``, at most ``limit`` bytes.

    Parameters
    ----------
    chunks : iterable of bytes
        The body as received.
    encodings : iterable of str
        The ``Content-Encoding`` tokens in the order they were applied (``identity``
        is skipped); each is undone, last first.
    limit : int
        The most bytes any step may produce, and the most that are received.

    Returns
    -------
    bytes
        The decoded body.

    Raises
    ------
    ReplyTooLarge
        More than ``limit`` bytes received or produced by any step; decoding stops
        there, so memory stays bounded by the limit.
    ValueError
        An encoding other than gzip/deflate/identity, or a corrupt stream.

    Examples
    --------
    >>> import gzip
    >>> inflate([gzip.compress(gzip.compress(b"hi"))], ["gzip", "gzip"])
    b'hi'
    >>> inflate([gzip.compress(bytes(10_000))], ["gzip"], limit=100)
    Traceback (most recent call last):
    ...
    texsketch.color.vlm._transport.ReplyTooLarge: reply inflates to more than 1048576 bytes
    """
    tokens = [t.strip().lower() for t in encodings if t.strip()]
    tokens = [t for t in tokens if t != "identity"]
    unknown = [t for t in tokens if t not in _WBITS]
    if unknown:
        raise ValueError(f"unsupported Content-Encoding {', '.join(unknown)}")
    steps = [_Inflater(t, limit) for t in reversed(tokens)]
    out: list[bytes] = []
    received = 0
    for chunk in chunks:
        received += len(chunk)
        if received > limit:
            raise ReplyTooLarge(f"reply larger than {MAX_REPLY_BYTES} bytes, cut off")
        parts = [chunk]
        for step in steps:
            parts = [b for p in parts for b in step.feed(p)]
        out.extend(parts)
    for i, step in enumerate(steps):  # what each step still holds
        parts = list(step.feed(b""))
        for later in steps[i + 1:]:
            parts = [b for p in parts for b in later.feed(p)]
        out.extend(parts)
    body = b"".join(out)
    if len(body) > limit:
        raise ReplyTooLarge(f"reply larger than {MAX_REPLY_BYTES} bytes, cut off")
    return body


class _Deadline:
    """The deadline of the request in flight, read by every socket operation."""

    def __init__(self) -> None:
        self.at: float | None = None

    def clamp(self, timeout: float | None) -> float | None:
        if self.at is None:
            return timeout
        left = self.at - time.monotonic()
        if left <= 0:
            raise TimeoutError("the reply did not complete in time")
        return left if timeout is None else min(timeout, left)


def _backend(deadline: _Deadline) -> Any:
    """A ``httpcore`` network backend whose socket operations end by the deadline."""
    httpcore: Any = require("httpcore", purpose=_PURPOSE)

    def clamp(t: float | None) -> float | None:
        try:
            return deadline.clamp(t)
        except TimeoutError as e:
            raise httpcore.ReadTimeout(str(e)) from None

    class Stream(httpcore.NetworkStream):
        def __init__(self, inner: Any) -> None:
            self.inner = inner

        def read(self, max_bytes: int, timeout: float | None = None) -> bytes:
            return bytes(self.inner.read(max_bytes, clamp(timeout)))

        def write(self, buffer: bytes, timeout: float | None = None) -> None:
            self.inner.write(buffer, clamp(timeout))

        def close(self) -> None:
            self.inner.close()

        def start_tls(self, ssl_context: Any, server_hostname: str | None = None,
                      timeout: float | None = None) -> Any:
            return Stream(self.inner.start_tls(ssl_context, server_hostname, clamp(timeout)))

        def get_extra_info(self, info: str) -> Any:
            return self.inner.get_extra_info(info)

    class Backend(httpcore.NetworkBackend):
        def __init__(self) -> None:
            self.inner = httpcore.SyncBackend()

        def connect_tcp(self, host: str, port: int, timeout: float | None = None,
                        local_address: str | None = None,
                        socket_options: Any = None) -> Any:
            return Stream(self.inner.connect_tcp(host, port, clamp(timeout), local_address,
                                                 socket_options))

        def connect_unix_socket(self, path: str, timeout: float | None = None,
                                socket_options: Any = None) -> Any:
            return Stream(self.inner.connect_unix_socket(path, clamp(timeout), socket_options))

        def sleep(self, seconds: float) -> None:
            self.inner.sleep(seconds)

    return Backend()


def _proxy_for(url: str) -> str | None:
    """The proxy the environment (``HTTPS_PROXY``, ``NO_PROXY``, ...) names for ``url``."""
    parts = urlsplit(url)
    host = parts.hostname or ""
    if urllib.request.proxy_bypass(host):
        return None
    return urllib.request.getproxies().get(parts.scheme)


def _error_message(body: bytes) -> str:
    """``error.message`` of an OpenAI-style error body, else the body's start."""
    text = body[:4000].decode("utf-8", "replace")
    try:
        obj = json.loads(text)
    except (ValueError, RecursionError):
        return text
    err = obj.get("error") if isinstance(obj, dict) else None
    msg = err.get("message") if isinstance(err, dict) else err
    return msg if isinstance(msg, str) and msg else text


class ChatClient:
    """A client of an OpenAI-compatible chat-completions endpoint.

    Parameters
    ----------
    base_url : str
        The API root, e.g. ``http://localhost:8000/v1`` (vLLM) or
        ``http://localhost:11434/v1`` (Ollama); requests go to
        ``{base_url}/chat/completions``.
    api_key : str
        Sent as ``Authorization: Bearer <api_key>`` (local servers ignore it).
    timeout : float
        Seconds for each request as a whole, headers and body.
    headers : mapping of str to str, optional
        More request headers (e.g. an organisation or a gateway's key).

    Raises
    ------
    InputError
        ``base_url`` is not an http(s) URL with a host.

    Examples
    --------
    >>> with ChatClient("http://localhost:8000/v1", timeout=5) as c:
    ...     c.url
    'http://localhost:8000/v1/chat/completions'
    >>> ChatClient("localhost:8000/v1")
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: base_url: expected an http(s) URL such as http://localhost:8000/v1, got 'localhost:8000/v1'
    """  # noqa: E501

    def __init__(self, base_url: str, api_key: str = "EMPTY", *, timeout: float = 60.0,
                 headers: Mapping[str, str] | None = None) -> None:
        httpcore: Any = require("httpcore", purpose=_PURPOSE)
        parts = urlsplit(str(base_url))
        if parts.scheme not in ("http", "https") or not parts.hostname:
            raise InputError(f"base_url: expected an http(s) URL such as "
                             f"http://localhost:8000/v1, got {str(base_url)!r}")
        self.base_url = str(base_url).rstrip("/")
        self.url = f"{self.base_url}/chat/completions"
        self.timeout = float(timeout)
        self._headers = [("Content-Type", "application/json"),
                         ("Accept", "application/json"),
                         ("Accept-Encoding", ", ".join(_WBITS)),
                         ("Authorization", f"Bearer {api_key}"),
                         *((str(k), str(v)) for k, v in (headers or {}).items())]
        self._deadline = _Deadline()
        proxy = _proxy_for(self.url)
        self._httpcore = httpcore
        self._pool = httpcore.ConnectionPool(
            network_backend=_backend(self._deadline), max_connections=4,
            proxy=httpcore.Proxy(proxy) if proxy else None)

    def __enter__(self) -> ChatClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the connections."""
        self._pool.close()

    def complete(self, payload: Mapping[str, Any], *, timeout: float | None = None) -> Any:
        """Send one chat-completions request and return the reply's JSON.

        Parameters
        ----------
        payload : mapping
            The request body (``model``, ``messages``, sampling settings, ...).
        timeout : float, optional
            Seconds for this request as a whole; default the client's ``timeout``.

        Returns
        -------
        object
            The decoded JSON body (a completion: ``choices[0].message.content``).

        Raises
        ------
        StatusError, RequestTimeout, ConnectError, ReplyTooLarge
            No usable reply (:class:`TransportError`).
        ValueError, RecursionError
            A 2xx body that is not JSON.
        """
        hc = self._httpcore
        limit = self.timeout if timeout is None else float(timeout)
        body = json.dumps(payload).encode("utf-8")
        self._deadline.at = time.monotonic() + limit
        try:
            with self._pool.stream("POST", self.url, headers=self._headers, content=body,
                                   extensions={"timeout": {k: limit for k in
                                                           ("connect", "read", "write",
                                                            "pool")}}) as resp:
                headers = {k.decode("latin-1").lower(): v.decode("latin-1")
                           for k, v in resp.headers}
                size = headers.get("content-length", "").strip()
                if size.isdigit() and int(size) > MAX_REPLY_BYTES:
                    raise ReplyTooLarge(
                        f"reply of {size} bytes is larger than {MAX_REPLY_BYTES}")
                encodings = headers.get("content-encoding", "").split(",")
                data = inflate(resp.iter_stream(), encodings)
        except hc.TimeoutException as e:
            raise RequestTimeout(str(e) or "the reply did not complete in time") from None
        except (hc.NetworkError, hc.ProtocolError, hc.UnsupportedProtocol, OSError) as e:
            raise ConnectError(str(e) or type(e).__name__) from None
        finally:
            self._deadline.at = None
        if not 200 <= resp.status < 300:
            raise StatusError(resp.status, _error_message(data), headers)
        return json.loads(data.decode("utf-8"))
