"""Test fixtures: tiny stand-ins for exported SAM models, built with ``onnx.helper``.

For tests, benchmarks and examples that need a working ``segment(method="sam")`` /
``--segmenter sam`` without model weights (the library never imports this module). Needs
the ``onnx`` package (the ``sam`` extra), imported only when a model is built::

    from texsketch.testing import make_decoder, make_encoder, scene
    sc = scene()
    enc, dec = make_encoder(), make_decoder(sc.shades)   # onnx.ModelProto; .SerializeToString()

They have the real input/output names and shapes and compute deterministic functions of the
image and the prompt, so the whole generator runs through onnxruntime:

* encoder: channel 0 (R) of the normalised, padded 1024² input, average-pooled to 256² and
  stored losslessly in the embedding with SpaceToDepth (16 of its 256 channels);
* decoder: recovers the 256² gray image (0–255) from the embedding, reads the gray level ``v``
  under the prompt point and returns, for the four mask tokens:
  0 (single-mask token) the whole frame, IoU 0.999 — the generator must drop it;
  1 pixels of gray ``v`` (logit ``amp[v]`` inside, −10 outside), IoU ``iou1[v]``;
  2 pixels of gray in ``[lo2[v], hi2[v]]`` (±10), IoU ``iou2[v]``;
  (both opened by a 3×3 cell square, which removes one-cell slivers and nothing else of
  the scene's shapes);
  3 the complement of mask 1, IoU ``iou3[v]``.
  The tables are indexed by the rounded gray level; grays not listed get IoU 0.3 everywhere.

The scene is designed at 4-pixel alignment so that at 1024 px the low-res cells map exactly
onto 4×4 pixel blocks; :func:`reference_mask` is an independent NumPy implementation of SAM's
bilinear mask upscaling (PyTorch ``F.interpolate(..., align_corners=False)`` semantics) to
compute the exact expected masks.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .errors import InputError

if TYPE_CHECKING:  # onnx is the optional ``sam`` extra, imported when a model is built
    import onnx

__all__ = ["Shade", "Scene", "make_encoder", "make_decoder", "scene", "reference_logits",
           "reference_mask", "PAPER", "INK"]

#: SAM's pixel normalisation (RGB, 0–255 scale) as the tiny encoder applies it.
MEAN0, STD0 = 123.675, 58.395
MEAN = np.array([123.675, 116.28, 103.53], np.float32)
STD = np.array([58.395, 57.12, 57.375], np.float32)
OPSET = 17


@dataclass(frozen=True)
class Shade:
    """Decoder behaviour for one gray level ``v`` of the scene (see the module docstring).

    Parameters
    ----------
    iou1 : float
        Predicted IoU of mask 1 (the pixels of gray ``v``).
    amp1 : float
        Logit of mask 1 inside (−10 outside); a small value makes the mask unstable.
    range2 : (int, int), optional
        The grays ``[lo, hi]`` of mask 2; default: ``v`` itself.
    iou2 : float
        Predicted IoU of mask 2.
    iou3 : float
        Predicted IoU of mask 3 (the complement of mask 1).

    Examples
    --------
    >>> Shade(iou1=0.95, range2=(150, 210)).iou2
    0.3
    """

    iou1: float = 0.3
    amp1: float = 10.0
    range2: tuple[int, int] | None = None
    iou2: float = 0.3
    iou3: float = 0.3


class _G:
    """Minimal graph builder."""

    def __init__(self) -> None:
        from onnx import helper, numpy_helper

        self.helper, self.numpy_helper = helper, numpy_helper
        self.nodes: list[Any] = []
        self.inits: list[Any] = []
        self.n = 0

    def const(self, value: Any, dtype: type = np.float32) -> str:
        self.n += 1
        name = f"c{self.n}"
        self.inits.append(self.numpy_helper.from_array(np.asarray(value, dtype), name))
        return name

    def op(self, op: str, *inputs: str, **attrs: Any) -> str:
        self.n += 1
        out = f"t{self.n}"
        self.nodes.append(self.helper.make_node(op, list(inputs), [out], **attrs))
        return out

    def out(self, op: str, name: str, *inputs: str, **attrs: Any) -> str:
        self.nodes.append(self.helper.make_node(op, list(inputs), [name], **attrs))
        return name

    def model(self, name: str, inputs: list[Any], outputs: list[Any]) -> onnx.ModelProto:
        import onnx

        h = self.helper
        graph = h.make_graph(self.nodes, name, inputs, outputs, self.inits)
        m = h.make_model(graph, opset_imports=[h.make_opsetid("", OPSET)])
        m.ir_version = 8
        onnx.checker.check_model(m)
        return m


def _vi(name: str, shape: list[int | str]) -> Any:
    from onnx import TensorProto, helper

    return helper.make_tensor_value_info(name, TensorProto.FLOAT, shape)


def _tp() -> Any:
    from onnx import TensorProto

    return TensorProto


def _embed_from_nchw(g: _G, x: str, out: str = "image_embeddings") -> str:
    r = g.op("Slice", x, g.const([0], np.int64), g.const([1], np.int64), g.const([1], np.int64))
    p = g.op("AveragePool", r, kernel_shape=[4, 4], strides=[4, 4])
    s = g.op("SpaceToDepth", p, blocksize=4)
    pads = g.const([0, 0, 0, 0, 0, 240, 0, 0], np.int64)
    return g.out("Pad", out, s, pads)


def make_encoder(
    layout: str = "nchw",
    *,
    output_name: str = "image_embeddings",
    input_name: str = "input_image",
    embed_hw: int = 64,
) -> onnx.ModelProto:
    """A tiny stand-in for an exported SAM image encoder (see the module docstring).

    Parameters
    ----------
    layout : {"nchw", "hwc"}
        The input of samexporter's two exports: ``"nchw"`` ``[1,3,1024,1024]``, normalised
        and padded, or ``"hwc"`` ``[H,W,3]`` on the 0–255 scale (preprocessing inside).
    output_name : str
        Name of the embedding output; another name makes a wrong model for error tests.
    input_name : str
        Name of the image input; likewise.
    embed_hw : int
        Side of the embedding (64 in SAM); other values divide 64 and make a wrong model.

    Returns
    -------
    onnx.ModelProto
        A checked model; ``.SerializeToString()`` gives the bytes of an ``.onnx`` file.

    Raises
    ------
    InputError
        An unknown ``layout``.

    Examples
    --------
    >>> enc = make_encoder()
    >>> [i.name for i in enc.graph.input], [o.name for o in enc.graph.output]
    (['input_image'], ['image_embeddings'])
    >>> dims = make_encoder("hwc").graph.input[0].type.tensor_type.shape.dim
    >>> [d.dim_param or d.dim_value for d in dims]
    ['image_height', 'image_width', 3]
    """
    g = _G()
    if layout == "nchw":
        x = input_name
        inputs = [_vi(input_name, [1, 3, 1024, 1024])]
    elif layout == "hwc":
        inputs = [_vi(input_name, ["image_height", "image_width", 3])]
        n = g.op("Div", g.op("Sub", input_name, g.const(MEAN)), g.const(STD))
        u = g.op("Unsqueeze", g.op("Transpose", n, perm=[2, 0, 1]), g.const([0], np.int64))
        hw = g.op("Slice", g.op("Shape", u), g.const([2], np.int64), g.const([4], np.int64))
        pad_hw = g.op("Sub", g.const([1024, 1024], np.int64), hw)
        pads = g.op("Concat", g.const([0, 0, 0, 0, 0, 0], np.int64), pad_hw, axis=0)
        x = g.op("Pad", u, pads)
    else:
        raise InputError(f"layout: unknown encoder layout {layout!r}; valid: nchw, hwc")
    emb = _embed_from_nchw(g, x, "emb_full")
    if embed_hw != 64:  # a wrong model for the error tests
        emb = g.op(
            "AveragePool", emb, kernel_shape=[64 // embed_hw] * 2, strides=[64 // embed_hw] * 2
        )
    g.out("Identity", output_name, emb)
    return g.model("tiny_sam_encoder", inputs, [_vi(output_name, [1, 256, embed_hw, embed_hw])])


def make_decoder(
    shades: dict[int, Shade],
    *,
    batched: bool = False,
    drop_input: str | None = None,
    drop_output: str | None = None,
    embed_hw: int = 64,
    single_mask: bool = False,
) -> onnx.ModelProto:
    """A tiny stand-in for an exported SAM mask decoder, with the official export's names.

    Parameters
    ----------
    shades : dict of int to Shade
        How the decoder answers a prompt on each gray level (e.g. :attr:`Scene.shades`);
        grays not listed get IoU 0.3 everywhere.
    batched : bool
        A dynamic batch axis of ``point_coords`` (many prompts per call) instead of the
        official export's fixed batch of 1.
    drop_input : str, optional
        Leave this input out of the graph (a wrong model for the error tests).
    drop_output : str, optional
        Leave this output out of the graph (likewise).
    embed_hw : int
        Side of the expected embedding (64 in SAM; other values make a wrong model).
    single_mask : bool
        Return only mask 1 (an export without multimask output).

    Returns
    -------
    onnx.ModelProto
        A checked model; ``.SerializeToString()`` gives the bytes of an ``.onnx`` file.

    Examples
    --------
    >>> dec = make_decoder(scene().shades)
    >>> [i.name for i in dec.graph.input]  # doctest: +NORMALIZE_WHITESPACE
    ['image_embeddings', 'point_coords', 'point_labels', 'mask_input', 'has_mask_input',
     'orig_im_size']
    >>> [o.name for o in make_decoder({}, drop_output="masks").graph.output]
    ['iou_predictions', 'low_res_masks']
    """
    tables = _decoder_tables(shades)
    g = _G()
    B = "B" if batched else 1
    gray, v, vi = _prompt_gray(g, embed_hw)

    def table(name: str) -> str:
        return g.op("Gather", g.const(tables[name]), vi)  # [B]

    m0, m1, m2, m3 = _decoder_masks(g, gray, v, table)

    def col(t: str) -> str:
        return g.op("Unsqueeze", t, g.const([1], np.int64))

    ious = [
        col(g.op("Add", g.op("Mul", v, g.const(0.0)), g.const(0.999))),
        col(table("iou1")),
        col(table("iou2")),
        col(table("iou3")),
    ]
    if single_mask:
        g.out("Identity", "low_res_masks", m1)
        g.out("Identity", "iou_predictions", ious[1])
        nm = 1
    else:
        g.out("Concat", "low_res_masks", m0, m1, m2, m3, axis=1)
        g.out("Concat", "iou_predictions", *ious, axis=1)
        nm = 4
    g.out("Identity", "masks", "low_res_masks")
    outputs = [
        _vi("masks", [B, nm, "H", "W"]),
        _vi("iou_predictions", [B, nm]),
        _vi("low_res_masks", [B, nm, 256, 256]),
    ]
    inputs = [
        _vi("image_embeddings", [1, 256, embed_hw, embed_hw]),
        _vi("point_coords", [B, "num_points", 2]),
        _vi("point_labels", [B, "num_points"]),
        _vi("mask_input", [1, 1, 256, 256]),
        _vi("has_mask_input", [1]),
        _vi("orig_im_size", [2]),
    ]
    if drop_input:  # a constant of the input's shape takes its place
        inputs = [i for i in inputs if i.name != drop_input]
        shape = _DECODER_INPUT_SHAPES[drop_input]
        g.inits.append(g.numpy_helper.from_array(np.zeros(shape, np.float32), drop_input))
    if drop_output:
        outputs = [o for o in outputs if o.name != drop_output]
    return g.model("tiny_sam_decoder", inputs, outputs)


#: The shapes of the decoder's inputs (batch 1) for a dropped one's stand-in constant.
_DECODER_INPUT_SHAPES = {"point_labels": [1, 2], "mask_input": [1, 1, 256, 256],
                         "has_mask_input": [1], "orig_im_size": [2], "point_coords": [1, 2, 2]}


def _decoder_tables(shades: dict[int, Shade]) -> dict[str, np.ndarray]:
    """Per gray level: the three masks' IoUs, mask 1's amplitude and mask 2's range."""
    t = {k: np.full(256, 0.3, np.float32) for k in ("iou1", "iou2", "iou3")}
    t["amp"] = np.full(256, 10.0, np.float32)
    t["lo2"] = np.arange(256, dtype=np.float32)
    t["hi2"] = np.arange(256, dtype=np.float32)
    for level, s in shades.items():
        t["iou1"][level], t["iou2"][level], t["iou3"][level] = s.iou1, s.iou2, s.iou3
        t["amp"][level] = s.amp1
        if s.range2 is not None:
            t["lo2"][level], t["hi2"][level] = s.range2
    return t


def _prompt_gray(g: _G, embed_hw: int) -> tuple[str, str, str]:
    """The picture decoded from the embedding, and the gray at each batch item's first
    prompt point (float, and rounded to an int64 table index).
    """
    emb = "image_embeddings"
    if embed_hw != 64:
        emb = g.op("Resize", emb, "", g.const([1, 1, 64 / embed_hw, 64 / embed_hw]), mode="nearest")
    e16 = g.op(
        "Slice", emb, g.const([0], np.int64), g.const([16], np.int64), g.const([1], np.int64)
    )
    z = g.op("DepthToSpace", e16, blocksize=4, mode="DCR")  # [1,1,256,256]
    gray = g.op("Add", g.op("Mul", z, g.const(STD0)), g.const(MEAN0))
    # the first prompt point of every batch item, in the 1024 frame
    pc = g.op("Gather", "point_coords", g.const(0, np.int64), axis=1)  # [B,2]
    cell = g.op("Floor", g.op("Div", pc, g.const(4.0)))
    cell = g.op("Clip", cell, g.const(0.0), g.const(255.0))
    cx = g.op("Gather", cell, g.const(0, np.int64), axis=1)
    cy = g.op("Gather", cell, g.const(1, np.int64), axis=1)
    idx = g.op("Cast", g.op("Add", g.op("Mul", cy, g.const(256.0)), cx), to=_tp().INT64)
    v = g.op("Gather", g.op("Reshape", gray, g.const([-1], np.int64)), idx)  # [B]
    vi = g.op("Cast", g.op("Clip", g.op("Round", v), g.const(0.0), g.const(255.0)), to=_tp().INT64)
    return gray, v, vi


def _opened(g: _G, m: str) -> str:
    """3×3 opening of a boolean cell mask: removes one-cell slivers (the blends along
    strokes of a resized image), keeps the 4-aligned shapes of the scene unchanged.
    """
    f = g.op("Cast", m, to=_tp().FLOAT)
    one = g.const(1.0)
    er = g.op(
        "Sub", one, g.op("MaxPool", g.op("Sub", one, f), kernel_shape=[3, 3], pads=[1, 1, 1, 1])
    )
    return g.op(
        "Greater", g.op("MaxPool", er, kernel_shape=[3, 3], pads=[1, 1, 1, 1]), g.const(0.5)
    )


def _decoder_masks(g: _G, gray: str, v: str,
                   table: Callable[[str], str]) -> tuple[str, str, str, str]:
    """The four mask logits: 0 everything, 1 the prompt's gray, 2 its shade's gray range,
    3 everything else; mask 0 also reads every other input (as the real decoder does).
    """

    def b111(t: str) -> str:
        return g.op("Reshape", t, g.const([-1, 1, 1, 1], np.int64))

    pos, neg = g.const(10.0), g.const(-10.0)
    diff = g.op("Abs", g.op("Sub", gray, b111(v)))  # [B,1,256,256]
    match = _opened(g, g.op("Less", diff, g.const(0.5)))
    m1 = g.op("Where", match, b111(table("amp")), neg)
    in2 = _opened(g,
        g.op(
            "And",
            g.op("GreaterOrEqual", gray, b111(table("lo2"))),
            g.op("LessOrEqual", gray, b111(table("hi2"))),
        ),
    )
    m2 = g.op("Where", in2, pos, neg)
    m3 = g.op("Where", match, neg, pos)
    m0 = g.op("Add", g.op("Mul", m1, g.const(0.0)), pos)
    # keep every input in the graph (the real decoder uses them all)
    inputs = ("mask_input", "has_mask_input", "orig_im_size", "point_labels")
    sums = [g.op("ReduceSum", name, keepdims=0) for name in inputs]
    total = sums[-1]
    for t in reversed(sums[:-1]):
        total = g.op("Add", t, total)
    return g.op("Add", m0, g.op("Mul", total, g.const(0.0))), m1, m2, m3


# -- the test scene --------------------------------------------------------------------

PAPER, INK = 255, 0


@dataclass(frozen=True)
class Scene:
    """A test picture and the gray-level table its decoder answers from.

    Parameters
    ----------
    image : (H, W) ndarray of float32
        The picture in [0, 1], the input of the segmenter.
    gray : (H, W) ndarray of uint8
        The same picture on the 0–255 scale.
    shades : dict of int to Shade
        The decoder's behaviour per gray level (for :func:`make_decoder`).

    Examples
    --------
    >>> sc = scene()
    >>> sc.image.shape, int(sc.gray[100, 100]), sc.shades[200].iou1
    ((768, 1024), 200, 0.95)
    """

    image: np.ndarray
    gray: np.ndarray
    shades: dict[int, Shade]


def _rect(a: np.ndarray, y0: int, y1: int, x0: int, x1: int, v: int, outline: int = 4) -> None:
    a[y0 - outline : y1 + outline, x0 - outline : x1 + outline] = INK
    a[y0:y1, x0:x1] = v


def scene(*, holes_and_islands: bool = False) -> Scene:
    """The test picture: a 1024 × 768 drawing, all edges on multiples of 4.

    ====  ===============================  ==========================================
    gray  where                            decoder
    ====  ===============================  ==========================================
    255   paper (touches the border)       IoU 0.96 → kept, later removed by the border filter
    0     4-px outlines                    IoU 0.3 → dropped
    200   A: y 96–480, x 96–608            IoU 0.95; mask 2 = A ∪ B (grays 150–210), IoU 0.97
    160   B inside A: y 192–320, x 192–384 IoU 0.93; mask 2 = A ∪ B, IoU 0.90
    100   C: y 96–352, x 704–928           IoU 0.85 → dropped at SAM's 0.88, kept at 0.80
    80    D: y 448–704, x 704–928          IoU 0.95, logit +0.5 inside → unstable
    40    E: y 560–704, x 96–352           IoU 0.92
    ====  ===============================  ==========================================

    With ``holes_and_islands``: F (gray 180, y 560–704, x 416–608, IoU 0.94) with an 8×8 hole
    of gray 120, and G (gray 60, IoU 0.94): a 48×48 block at y 24–72, x 640–688 plus an 8×8
    island at y 732–740, x 40–48.

    Parameters
    ----------
    holes_and_islands : bool
        Add F and G, for ``min_mask_region_area``.

    Returns
    -------
    Scene
        The picture and its decoder table.

    Examples
    --------
    >>> sc = scene(holes_and_islands=True)
    >>> sorted(sc.shades), int(sc.gray[620, 500])
    ([0, 40, 60, 80, 100, 160, 180, 200, 255], 120)
    """
    a = np.full((768, 1024), PAPER, np.uint8)
    _rect(a, 96, 480, 96, 608, 200)
    _rect(a, 192, 320, 192, 384, 160)
    _rect(a, 96, 352, 704, 928, 100)
    _rect(a, 448, 704, 704, 928, 80)
    _rect(a, 560, 704, 96, 352, 40)
    shades = {
        PAPER: Shade(iou1=0.96),
        INK: Shade(iou1=0.3),
        200: Shade(iou1=0.95, range2=(150, 210), iou2=0.97),
        160: Shade(iou1=0.93, range2=(150, 210), iou2=0.90),
        100: Shade(iou1=0.85),
        80: Shade(iou1=0.95, amp1=0.5),
        40: Shade(iou1=0.92),
    }
    if holes_and_islands:
        _rect(a, 560, 704, 416, 608, 180)
        a[616:624, 496:504] = 120
        a[24:72, 640:688] = 60
        a[728:740, 40:52] = 60
        shades[180] = Shade(iou1=0.94)
        shades[60] = Shade(iou1=0.94)
    return Scene(image=a.astype(np.float32) / 255.0, gray=a, shades=shades)


# -- independent reference of SAM's mask upscaling ---------------------------------------


def _interp_matrix(n_in: int, n_out: int) -> np.ndarray:
    """(n_out, n_in) bilinear weights, half-pixel centres, edge clamp (align_corners=False)."""
    w = np.zeros((n_out, n_in))
    scale = n_in / n_out
    for j in range(n_out):
        s = max((j + 0.5) * scale - 0.5, 0.0)
        i0 = min(int(np.floor(s)), n_in - 1)
        i1 = min(i0 + 1, n_in - 1)
        f = s - i0
        w[j, i0] += 1 - f
        w[j, i1] += f
    return w


def reference_logits(cells: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """SAM's post-processing of (256, 256) logits for an image of ``shape`` (longest = 1024).

    Bilinear upscaling to 1024² with half-pixel centres and edge clamping (PyTorch's
    ``F.interpolate(..., align_corners=False)``), then the crop to ``shape``.

    Parameters
    ----------
    cells : (256, 256) ndarray
        Low-resolution mask logits.
    shape : (int, int)
        ``(h, w)`` of the image, its longer side 1024.

    Returns
    -------
    (h, w) ndarray of float64
        The logits at full resolution.

    Raises
    ------
    InputError
        The longer side of ``shape`` is not 1024.

    Examples
    --------
    A step between cells 127 and 128 becomes a ramp across pixels 510–513:

    >>> cells = np.zeros((256, 256)); cells[:, 128:] = 8.0
    >>> up = reference_logits(cells, (768, 1024))
    >>> up.shape, up[0, 508:516].tolist()
    ((768, 1024), [0.0, 0.0, 1.0, 3.0, 5.0, 7.0, 8.0, 8.0])
    """
    h, w = shape
    if max(h, w) != 1024:
        raise InputError(f"shape: the longer side must be 1024 (SAM's input), got {shape}")
    up = _interp_matrix(256, 1024) @ cells @ _interp_matrix(256, 1024).T
    return up[:h, :w]


def reference_mask(scene_gray: np.ndarray, grays: Iterable[int],
                   inside: float = 10.0) -> np.ndarray:
    """The mask SAM's post-processing gives for the pixels whose gray is in ``grays``.

    Parameters
    ----------
    scene_gray : (h, w) ndarray of uint8
        A 4-aligned scene (:attr:`Scene.gray`), its longer side 1024, whose regions are
        all at least 3 cells = 12 px wide.
    grays : iterable of int
        The gray levels inside the mask.
    inside : float
        The logit inside (−10 outside), as the decoder's ``amp1``.

    Returns
    -------
    (h, w) ndarray of bool
        Where the upscaled logits (:func:`reference_logits`) are positive.

    Examples
    --------
    >>> sc = scene()
    >>> m = reference_mask(sc.gray, [160])  # B: y 192–320, x 192–384
    >>> bool(m[250, 300]), bool(m[100, 100])
    (True, False)
    >>> int(m.sum()), 128 * 192  # the bilinear upscaling rounds off the 4 corner pixels
    (24572, 24576)
    """
    h, w = scene_gray.shape
    frame = np.full((1024, 1024), -1, np.int16)
    frame[:h, :w] = scene_gray
    cells = frame[::4, ::4]  # 4-aligned scene: one value per 4×4 block
    logits = np.where(np.isin(cells, list(grays)), inside, -10.0)
    return reference_logits(logits, (h, w)) > 0
