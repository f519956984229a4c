"""A real chat-completions HTTP server on 127.0.0.1 for the VLM planner tests.

``ChatServer(reply)`` listens on an ephemeral port; every POST to
``/v1/chat/completions`` is recorded (decoded JSON body) and answered by
``reply(body, n)`` (``n`` = 0-based request index), which returns one of
``("content", text)``, ``("status", code, message)``, ``("stall", seconds, text)``,
``("raw", code, headers, body_bytes)`` (any reply, byte for byte) or
``("drip", seconds, body_bytes)`` (a 200 whose body arrives one byte every ``seconds``)
or ``("chunked", n_bytes)`` (a 200 JSON body of ``n_bytes`` in 64 KB chunks, no length).
"""

from __future__ import annotations

import json
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer


class ChatServer:
    def __init__(self, reply):
        self.reply = reply
        self.requests: list[dict] = []
        self.paths: list[str] = []
        self.headers: list[dict] = []
        self._lock = threading.Lock()
        server = self

        class Handler(BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"

            def log_message(self, *a):  # keep pytest output clean
                pass

            def do_POST(self):  # noqa: N802
                n_bytes = int(self.headers.get("Content-Length", 0))
                body = json.loads(self.rfile.read(n_bytes) or b"{}")
                with server._lock:
                    n = len(server.requests)
                    server.requests.append(body)
                    server.paths.append(self.path)
                    server.headers.append(dict(self.headers))
                if self.path != "/v1/chat/completions":
                    return self._send(404, {"error": {"message": f"no route {self.path}"}})
                action = server.reply(body, n)
                if action[0] == "status":
                    return self._send(action[1], {"error": {"message": action[2]}})
                if action[0] == "raw":
                    return self._raw(action[1], action[2], action[3])
                if action[0] == "drip":
                    return self._drip(action[1], action[2])
                if action[0] == "chunked":
                    return self._chunked(action[1])
                if action[0] == "stall":
                    time.sleep(action[1])
                    text = action[2]
                else:
                    text = action[1]
                return self._send(200, completion(text, body.get("model", "m")))

            def _raw(self, code, headers, data):
                try:
                    self.send_response(code)
                    for k, v in headers.items():
                        self.send_header(k, v)
                    if "Content-Length" not in headers:
                        self.send_header("Content-Length", str(len(data)))
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):
                    pass

            def _chunked(self, n_bytes):
                try:
                    self.send_response(200)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Transfer-Encoding", "chunked")
                    self.end_headers()
                    piece = b" " * 65536
                    for _ in range(n_bytes // len(piece)):
                        self.wfile.write(b"%x\r\n%s\r\n" % (len(piece), piece))
                    self.wfile.write(b"0\r\n\r\n")
                    self.wfile.flush()
                except (BrokenPipeError, ConnectionResetError):
                    pass

            def _drip(self, seconds, data):
                try:
                    self.send_response(200)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(data)))
                    self.end_headers()
                    for i in range(len(data)):
                        self.wfile.write(data[i:i + 1])
                        self.wfile.flush()
                        time.sleep(seconds)
                except (BrokenPipeError, ConnectionResetError):
                    pass

            def _send(self, code, obj):
                data = json.dumps(obj).encode()
                try:
                    self.send_response(code)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(data)))
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):
                    pass

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)

    @property
    def base_url(self) -> str:
        return f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.httpd.shutdown()
        self.httpd.server_close()
        self.thread.join(5)


def completion(text, model):
    return {
        "id": "chatcmpl-test",
        "object": "chat.completion",
        "created": 0,
        "model": model,
        "choices": [
            {
                "index": 0,
                "message": {"role": "assistant", "content": text},
                "finish_reason": "stop",
            }
        ],
        "usage": {"prompt_tokens": 1, "completion_tokens": 1, "total_tokens": 2},
    }


def answer(obj="region", h=210, s=60, l=50, concept="test palette", why="because"):
    return json.dumps(
        {"identified_object": obj, "palette_concept": concept, "H": h, "S": s, "L": l,
         "rationale": why}
    )


#: One colour per family of ``texsketch.metrics.COLOR_FAMILIES`` (HSL, percent), which a
#: labelled fake answers with (checked in tests/test_semantic_metric.py).
FAMILY_HSL = {
    "black": (0, 0, 15), "white": (40, 20, 95), "grey": (220, 4, 55), "pink": (345, 75, 80),
    "red": (355, 75, 42), "purple": (275, 45, 45), "cream": (43, 60, 84),
    "orange": (28, 85, 55), "yellow": (48, 90, 58), "brown": (28, 50, 33),
    "green": (110, 45, 42), "blue": (218, 55, 50),
}


def highlighted_region(body, labels):
    """The region id a request's picture highlights (most red pixels), or None.

    The picture is the sketch in grey with one region in bright red and a dark red border
    (texsketch.color.vlm.region_image); ``labels`` is the full-size label map.
    """
    import base64

    import cv2
    import numpy as np

    url = next(part["image_url"]["url"] for m in body["messages"] if m["role"] == "user"
               for part in m["content"] if part.get("type") == "image_url")
    png = base64.b64decode(url.split(",", 1)[1])
    rgb = cv2.cvtColor(cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR),
                       cv2.COLOR_BGR2RGB).astype(int)
    red = (rgb[..., 0] > rgb[..., 1] + 60) & (rgb[..., 0] > rgb[..., 2] + 60)
    small = cv2.resize(np.asarray(labels, np.int32).astype(np.float32),
                       (rgb.shape[1], rgb.shape[0]), interpolation=cv2.INTER_NEAREST)
    ids, counts = np.unique(small[red & (small > 0)].astype(int), return_counts=True)
    return int(ids[np.argmax(counts)]) if ids.size else None


def labelled_reply(item, regions):
    """A ``reply`` that answers each request with the highlighted region's labelled colour.

    ``item`` is a ``texsketch.metrics.LabelledSketch`` and ``regions`` its segmentation:
    the region the picture highlights is found from the red pixels, and the answer names
    its labelled role and gives the first of its acceptable families (in
    ``FAMILY_HSL`` order). A picture that highlights no labelled region gets status 400.
    """
    fams = item.labels(regions)
    roles = {}
    for r in item.regions:
        rid = int(regions.labels[r.at[1], r.at[0]])
        roles.setdefault(rid, r.role)
    order = list(FAMILY_HSL)

    def reply(body, n):
        rid = highlighted_region(body, regions.labels)
        if rid not in fams:
            return ("status", 400, f"request {n}: no labelled region highlighted")
        fam = min(fams[rid], key=order.index)
        h, s, l = FAMILY_HSL[fam]
        return ("content", answer(roles.get(rid, "region"), h, s, l, "labelled",
                                  f"labelled {fam}"))

    return reply
