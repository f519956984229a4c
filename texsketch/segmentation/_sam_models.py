"""Exported Segment Anything models on onnxruntime: loading, validation, preprocessing.

Supported exports (detected from the graph's input/output names and shapes):

* decoder — segment-anything's ``scripts/export_onnx_model.py`` (SAM ViT-B/L/H, MobileSAM,
  and samexporter's ``export_decoder``): inputs ``image_embeddings [1,256,64,64]``,
  ``point_coords [1,N,2]``, ``point_labels [1,N]``, ``mask_input [1,1,256,256]``,
  ``has_mask_input [1]``, ``orig_im_size [2]``; outputs ``masks``, ``iou_predictions``,
  ``low_res_masks``. Only ``iou_predictions`` and ``low_res_masks`` are read: the upscaling to
  the image size is done here, exactly as SAM's predictor does it, because the exported
  ``masks`` output freezes the crop of the dummy image used at export time (and computing it
  at full size on every call would be wasted: ``orig_im_size`` is fed as 256 × 256).
  A decoder whose ``point_coords`` batch axis is dynamic is fed ``points_per_batch`` prompts
  per call; the official export has a fixed batch of 1 and is called once per point.
* encoder — samexporter's ``export_encoder``: input ``input_image`` either ``[1,3,1024,1024]``
  (normalised, padded) or ``[H,W,3]`` float 0–255 (``--use-preprocess``: resized only),
  output ``image_embeddings [1,256,64,64]``.

onnxruntime is imported only here (:func:`texsketch._optional.require`), when a model is
loaded.
"""

from __future__ import annotations

import os
import threading
import time
from dataclasses import dataclass, field
from types import ModuleType
from typing import TYPE_CHECKING, Any, Protocol, TypeAlias

import numpy as np
from PIL import Image

from .._optional import require
from ..errors import InputError

if TYPE_CHECKING:  # the sam extra
    import onnx

__all__ = [
    "ModelSource",
    "IMG_SIZE",
    "PIXEL_MEAN",
    "PIXEL_STD",
    "SamModels",
    "load_sam_models",
    "resized_shape",
    "encoder_input",
]

#: Side of SAM's square input frame; the longest image side is resized to it.
IMG_SIZE = 1024
#: SAM's pixel normalisation, RGB, on the 0–255 scale.
PIXEL_MEAN = (123.675, 116.28, 103.53)
PIXEL_STD = (58.395, 57.12, 57.375)
#: Shapes of the prompt-encoder side of the decoder (embedding 64², low-res masks 256²).
EMBED_SHAPE = (1, 256, 64, 64)
LOW_RES = 256

_DECODER_INPUTS = {
    "image_embeddings": EMBED_SHAPE,
    "point_coords": (1, None, 2),
    "point_labels": (1, None),
    "mask_input": (1, 1, LOW_RES, LOW_RES),
    "has_mask_input": (1,),
    "orig_im_size": (2,),
}
_DECODER_OUTPUTS = {
    "iou_predictions": (None, None),
    "low_res_masks": (None, None, LOW_RES, LOW_RES),
}
_ENCODER_LAYOUTS = {
    "nchw": (1, 3, IMG_SIZE, IMG_SIZE),
    "hwc": (None, None, 3),
}

_ORT_TYPES = {
    "tensor(float)": np.float32,
    "tensor(double)": np.float64,
    "tensor(float16)": np.float16,
    "tensor(int64)": np.int64,
    "tensor(int32)": np.int32,
}


def resized_shape(h: int, w: int, long_side: int = IMG_SIZE) -> tuple[int, int]:
    """Shape after resizing the longest side to ``long_side`` (SAM's ``ResizeLongestSide``).

    Parameters
    ----------
    h, w : int
        The image's shape.
    long_side : int
        The new length of the longer side.

    Returns
    -------
    (int, int)
        ``(h', w')``, rounded half up as SAM does.

    Examples
    --------
    >>> resized_shape(768, 1024), resized_shape(1500, 2250), resized_shape(100, 30)
    ((768, 1024), (683, 1024), (1024, 307))
    """
    scale = long_side * 1.0 / max(h, w)
    return int(h * scale + 0.5), int(w * scale + 0.5)


def _to_rgb_uint8(image: np.ndarray) -> np.ndarray:
    img = np.asarray(image)
    if img.ndim == 2:
        img = np.repeat(img[:, :, None], 3, axis=2)
    if img.ndim != 3 or img.shape[2] != 3:
        raise InputError(f"image: expected (H, W) or (H, W, 3), got shape {img.shape}")
    if img.dtype == np.uint8:
        return np.ascontiguousarray(img)
    if img.dtype == bool or not np.issubdtype(img.dtype, np.number):
        raise InputError(f"image: expected a float image in [0, 1] or uint8, got {img.dtype}")
    img = np.nan_to_num(img.astype(np.float64), nan=1.0)
    return np.round(np.clip(img, 0.0, 1.0) * 255.0).astype(np.uint8)


def encoder_input(image: np.ndarray, layout: str = "nchw") -> np.ndarray:
    """SAM's image preprocessing for the encoder.

    The image is converted to 8-bit RGB (a grayscale sketch is replicated into three channels),
    its longest side is resized to 1024 with bilinear filtering (PIL, as SAM's
    ``ResizeLongestSide``), then for the ``"nchw"`` layout it is normalised with
    :data:`PIXEL_MEAN` / :data:`PIXEL_STD` and zero-padded bottom/right to 1024².

    Parameters
    ----------
    image : (H, W) or (H, W, 3) ndarray
        Float in [0, 1] (1 = white) or uint8.
    layout : {"nchw", "hwc"}
        ``"nchw"``: ``(1, 3, 1024, 1024)`` float32, normalised and padded.
        ``"hwc"``: ``(h', w', 3)`` float32 on the 0–255 scale, resized only (for encoders
        exported with their own preprocessing).

    Returns
    -------
    ndarray of float32
        The encoder's input in the layout.

    Raises
    ------
    InputError
        An image of the wrong shape or dtype, or an unknown layout.

    Examples
    --------
    >>> x = encoder_input(np.ones((10, 20), np.float32))
    >>> x.shape, round(float(x[0, 0, 0, 0]), 4), float(x[0, 0, -1, -1])
    ((1, 3, 1024, 1024), 2.2489, 0.0)
    """
    rgb = _to_rgb_uint8(image)
    h, w = rgb.shape[:2]
    nh, nw = resized_shape(h, w)
    if (nh, nw) != (h, w):
        rgb = np.asarray(Image.fromarray(rgb).resize((nw, nh), resample=Image.Resampling.BILINEAR))
    x: np.ndarray = rgb.astype(np.float32)
    if layout == "hwc":
        return x
    if layout != "nchw":
        raise InputError(f"layout: unknown encoder layout {layout!r}; valid: nchw, hwc")
    x = (x - np.asarray(PIXEL_MEAN, np.float32)) / np.asarray(PIXEL_STD, np.float32)
    out = np.zeros((1, 3, IMG_SIZE, IMG_SIZE), np.float32)
    out[0, :, :nh, :nw] = x.transpose(2, 0, 1)
    return out


# -- validation ------------------------------------------------------------------------


def _fmt_shape(shape: tuple[int | None, ...]) -> str:
    return "[" + ",".join("N" if d is None else str(d) for d in shape) + "]"


def _dims(arg: Any) -> tuple[int | None, ...]:
    """Static dims as ints, symbolic/unknown dims as None."""
    return tuple(d if isinstance(d, int) and d > 0 else None for d in (arg.shape or ()))


def _signature(args: list[Any]) -> str:
    return ", ".join(f"{a.name} {_fmt_shape(_dims(a))}" for a in args) or "nothing"


def _shape_ok(actual: tuple, expected: tuple) -> bool:
    if len(actual) != len(expected):
        return False
    return all(e is None or a is None or a == e for a, e in zip(actual, expected, strict=True))


def _expected_text(spec: dict) -> str:
    return ", ".join(f"{k} {_fmt_shape(v)}" for k, v in spec.items())


def _check_io(what: str, source: str, args: list[Any], spec: dict, kind: str,
              file_io: str) -> None:
    by_name = {a.name: a for a in args}
    problems = []
    for name, shape in spec.items():
        if name not in by_name:
            problems.append(f"missing {kind} {name!r}")
        elif not _shape_ok(_dims(by_name[name]), shape):
            problems.append(
                f"{kind} {name!r} has shape {_fmt_shape(_dims(by_name[name]))}, "
                f"expected {_fmt_shape(shape)}"
            )
    if problems:
        raise InputError(
            f"{what}: {source} is not a SAM/MobileSAM {what} export ({'; '.join(problems)}); "
            f"expected {kind}s {_expected_text(spec)}; the file has {file_io}"
        )


def _describe(sess: OrtSession) -> str:
    return f"inputs {_signature(sess.get_inputs())} and outputs {_signature(sess.get_outputs())}"


def _sam2_hint(sess: OrtSession) -> str:
    names = {a.name for a in sess.get_inputs()} | {a.name for a in sess.get_outputs()}
    if {"high_res_feats_0", "image_embed"} & names:
        return " (this looks like a SAM 2 export, which is not supported)"
    if "batched_point_coords" in names or "batched_images" in names:
        return " (this looks like an EfficientSAM export, which is not supported)"
    return ""


# -- loading ---------------------------------------------------------------------------

_CACHE: dict = {}
_CACHE_LOCK = threading.Lock()
_CACHE_SIZE = 4


def _session(model: ModelSource, what: str, threads: int | None) -> tuple[OrtSession, str]:
    """An onnxruntime session from a path, bytes, onnx.ModelProto or a session."""
    ort = require("onnxruntime", purpose="method: the 'sam' segmenter")
    if isinstance(model, ort.InferenceSession):
        return model, "the given session"
    if hasattr(model, "SerializeToString"):  # onnx.ModelProto
        data, source = bytes(model.SerializeToString()), "the given model"
    elif isinstance(model, (bytes, bytearray)):
        data, source = bytes(model), "the given bytes"
    elif isinstance(model, (str, os.PathLike)):
        path = os.fspath(model)
        source = repr(path)
        if not os.path.isfile(path):
            raise InputError(f"{what}: ONNX file {path!r} does not exist")
        st = os.stat(path)
        key = (os.path.realpath(path), st.st_mtime_ns, st.st_size, threads)
        with _CACHE_LOCK:
            if key in _CACHE:
                return _CACHE[key], source
        sess = _make_session(ort, path, what, source, threads)
        with _CACHE_LOCK:
            _CACHE[key] = sess
            while len(_CACHE) > _CACHE_SIZE:
                _CACHE.pop(next(iter(_CACHE)))
        return sess, source
    else:
        raise InputError(
            f"{what}: expected a path to an .onnx file, bytes, an onnx.ModelProto or an "
            f"onnxruntime.InferenceSession, got {type(model).__name__}"
        )
    return _make_session(ort, data, what, source, threads), source


def _check_threads(threads: object) -> int | None:
    """``threads`` if it is None or an integer in [1, the core count]; else one line."""
    if threads is None:
        return None
    cores = os.cpu_count() or 1
    if isinstance(threads, bool) or not isinstance(threads, int) or not 1 <= threads <= cores:
        raise InputError(f"threads: expected an integer in [1, {cores}] (the number of cores), "
                         f"got {threads!r}")
    return threads


def _check_source(model: object, what: str) -> None:
    """A model given as a path must be a file (checked for both before loading either)."""
    if isinstance(model, str | os.PathLike) and not os.path.isfile(model):
        raise InputError(f"{what}: ONNX file {os.fspath(model)!r} does not exist")


def _make_session(ort: ModuleType, model: str | bytes, what: str, source: str,
                  threads: int | None) -> OrtSession:
    opts = ort.SessionOptions()
    opts.log_severity_level = 3
    if threads is not None:
        opts.intra_op_num_threads = _check_threads(threads)
        opts.inter_op_num_threads = 1
    try:
        return ort.InferenceSession(model, sess_options=opts, providers=["CPUExecutionProvider"])
    except Exception as e:  # onnxruntime raises its own exception types
        msg = " ".join(str(e).split())[:300]
        raise InputError(f"{what}: onnxruntime cannot load {source}: {msg}") from None


class OrtSession(Protocol):
    """What is used of an ``onnxruntime.InferenceSession`` (onnxruntime is optional)."""

    def get_inputs(self) -> list[Any]:
        """The graph's inputs (``.name``, ``.shape``, ``.type``)."""

    def get_outputs(self) -> list[Any]:
        """The graph's outputs."""

    def run(self, output_names: list[str], input_feed: dict[str, np.ndarray]) -> list[Any]:
        """The named outputs for one feed of inputs.

        Parameters
        ----------
        output_names : list of str
            The outputs to compute.
        input_feed : dict of str to ndarray
            Every input of the graph, by name.

        Returns
        -------
        list of ndarray
            The outputs, in the order of ``output_names``.
        """


#: A model as :func:`load_sam_models` takes it: an ``.onnx`` path, its bytes, an
#: ``onnx.ModelProto`` or an ``onnxruntime.InferenceSession``.
ModelSource: TypeAlias = "str | os.PathLike[str] | bytes | bytearray | onnx.ModelProto | OrtSession"


@dataclass
class SamModels:
    """A validated SAM encoder/decoder pair and counters of their use.

    Build it with :func:`load_sam_models`. The counters accumulate over every call (reset
    with :meth:`reset_counters`), so the generator's own time is the total minus inference.

    Parameters
    ----------
    encoder : onnxruntime.InferenceSession
        The image encoder.
    decoder : onnxruntime.InferenceSession
        The mask decoder.
    encoder_layout : {"nchw", "hwc"}
        The encoder's input (see :func:`encoder_input`).
    decoder_batched : bool
        Whether the decoder takes many prompts per call.
    encoder_source, decoder_source : str
        Where each model came from, for messages.
    encoder_calls, decoder_calls : int
        Calls so far.
    encoder_seconds, decoder_seconds : float
        Inference time so far.
    _dtypes : dict of str to numpy dtype
        The decoder's input types (private).
    """

    encoder: OrtSession
    decoder: OrtSession
    encoder_layout: str
    decoder_batched: bool
    encoder_source: str = ""
    decoder_source: str = ""
    encoder_calls: int = 0
    decoder_calls: int = 0
    encoder_seconds: float = 0.0
    decoder_seconds: float = 0.0
    _dtypes: dict = field(default_factory=dict, repr=False)

    def reset_counters(self) -> None:
        """Set the call counters and seconds to zero."""
        self.encoder_calls = self.decoder_calls = 0
        self.encoder_seconds = self.decoder_seconds = 0.0

    def embed(self, image: np.ndarray) -> np.ndarray:
        """The encoder's image embedding.

        Parameters
        ----------
        image : (H, W) or (H, W, 3) ndarray
            Float in [0, 1] or uint8 (see :func:`encoder_input`).

        Returns
        -------
        (1, 256, 64, 64) ndarray of float32
            The embedding.

        Raises
        ------
        InputError
            The encoder returns an embedding of another shape.
        """
        x = encoder_input(image, self.encoder_layout)
        name = self.encoder.get_inputs()[0].name
        t0 = time.perf_counter()
        (emb,) = self.encoder.run(["image_embeddings"], {name: x})
        self.encoder_seconds += time.perf_counter() - t0
        self.encoder_calls += 1
        emb = np.asarray(emb, np.float32)
        if emb.shape != EMBED_SHAPE:
            raise InputError(
                f"encoder: {self.encoder_source} returned image_embeddings of shape "
                f"{list(emb.shape)}, expected {list(EMBED_SHAPE)}"
            )
        return emb

    def decode(self, embedding: np.ndarray, coords: np.ndarray,
               size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
        """Low-resolution mask logits and predicted IoUs for single-point prompts.

        Parameters
        ----------
        embedding : (1, 256, 64, 64) float32
            From :meth:`embed`.
        coords : (B, 2) float
            One positive point per prompt, (x, y) in the 1024 frame.
        size : (h, w)
            Size of the image (or crop) the embedding was computed from. Not fed to the
            decoder: ``orig_im_size`` only sizes the ``masks`` output, which is not read, so
            it is set to 256 × 256 to keep the decoder's own upscaling (every call, thrown
            away) small; ``low_res_masks`` and ``iou_predictions`` do not depend on it.

        Returns
        -------
        low_res : (B, C, 256, 256) float32
            Mask logits; C = 4 for multimask exports (index 0 = single-mask token) or 1.
        iou : (B, C) float32
            Predicted IoU of every mask.

        Raises
        ------
        InputError
            The decoder returns outputs of other shapes.
        """
        b = coords.shape[0]
        pts = np.zeros((b, 2, 2), np.float32)
        pts[:, 0] = coords  # the padding point (0, 0) with label -1: there is no box
        labels = np.tile(np.array([1.0, -1.0], np.float32), (b, 1))
        fixed = {
            "image_embeddings": embedding,
            "mask_input": np.zeros((1, 1, LOW_RES, LOW_RES), np.float32),
            "has_mask_input": np.zeros(1, np.float32),
            "orig_im_size": np.array([LOW_RES, LOW_RES], np.float32),
        }
        fixed = {k: v.astype(self._dtypes.get(k, np.float32), copy=False) for k, v in fixed.items()}
        step = b if self.decoder_batched else 1
        lows, ious = [], []
        ct = self._dtypes.get("point_coords", np.float32)
        lt = self._dtypes.get("point_labels", np.float32)
        for i in range(0, b, step):
            feed = dict(
                fixed,
                point_coords=pts[i : i + step].astype(ct),
                point_labels=labels[i : i + step].astype(lt),
            )
            t0 = time.perf_counter()
            iou, low = self.decoder.run(["iou_predictions", "low_res_masks"], feed)
            self.decoder_seconds += time.perf_counter() - t0
            self.decoder_calls += 1
            lows.append(np.asarray(low, np.float32))
            ious.append(np.asarray(iou, np.float32))
        low = np.concatenate(lows, axis=0)
        iou = np.concatenate(ious, axis=0)
        if (
            low.ndim != 4
            or low.shape[0] != b
            or low.shape[2:] != (LOW_RES, LOW_RES)
            or (iou.shape != low.shape[:2])
        ):
            raise InputError(
                f"decoder: {self.decoder_source} returned low_res_masks {list(low.shape)} and "
                f"iou_predictions {list(iou.shape)}, expected [{b},C,256,256] and [{b},C]"
            )
        return low, iou


def load_sam_models(encoder: ModelSource | SamModels | None,
                    decoder: ModelSource | SamModels | None, *,
                    threads: int | None = None) -> SamModels:
    """Load and validate an exported SAM (or MobileSAM) encoder/decoder pair.

    Parameters
    ----------
    encoder, decoder : path, bytes, onnx.ModelProto, onnxruntime.InferenceSession or SamModels
        The exported models (see the module docstring for the supported layouts).
        Sessions loaded from a path are cached by (path, mtime, size, threads).
    threads : int, optional
        onnxruntime intra-op threads, at most the number of cores; default:
        onnxruntime's choice (all cores).

    Returns
    -------
    SamModels
        The two sessions, the encoder's input layout and whether the decoder is batched.

    Raises
    ------
    InputError
        When onnxruntime is missing, a model is not given, a file is missing or unreadable,
        or a graph does not have the expected inputs/outputs: one line listing what was
        expected and what the file has.

    Examples
    --------
    >>> from texsketch.testing import make_decoder, make_encoder
    >>> models = load_sam_models(make_encoder("hwc"), make_decoder({}, batched=True))
    >>> models.encoder_layout, models.decoder_batched, models.encoder_source
    ('hwc', True, 'the given model')
    >>> try:
    ...     load_sam_models(make_encoder(), make_decoder({}, drop_output="low_res_masks"))
    ... except InputError as e:
    ...     print(str(e).split("; ")[0])  # doctest: +NORMALIZE_WHITESPACE
    decoder: the given model is not a SAM/MobileSAM decoder export
    (missing output 'low_res_masks')
    """
    if isinstance(encoder, SamModels):
        encoder = encoder.encoder
    if isinstance(decoder, SamModels):
        decoder = decoder.decoder
    if encoder is None or decoder is None:
        raise InputError(
            "encoder: the 'sam' segmenter needs exported ONNX models: pass encoder=E.onnx and "
            "decoder=D.onnx (CLI: --sam-encoder/--sam-decoder); see docs/sam.md"
        )
    _check_threads(threads)  # before onnxruntime starts any thread pool
    _check_source(encoder, "encoder")
    _check_source(decoder, "decoder")
    enc, enc_src = _session(encoder, "encoder", threads)
    dec, dec_src = _session(decoder, "decoder", threads)

    # encoder: input_image in one of two layouts, output image_embeddings
    ins, outs = enc.get_inputs(), enc.get_outputs()
    layout = None
    if len(ins) == 1 and ins[0].name == "input_image":
        for name, shape in _ENCODER_LAYOUTS.items():
            if _shape_ok(_dims(ins[0]), shape):
                layout = name
    out_ok = any(o.name == "image_embeddings" and _shape_ok(_dims(o), EMBED_SHAPE) for o in outs)
    if layout is None or not out_ok:
        got = _describe(enc) + _sam2_hint(enc)
        raise InputError(
            f"encoder: {enc_src} is not a SAM/MobileSAM encoder export; expected input "
            f"input_image [1,3,1024,1024] (or [H,W,3] with embedded preprocessing) and output "
            f"image_embeddings {_fmt_shape(EMBED_SHAPE)}; the file has {got}"
        )
    got = _describe(dec) + _sam2_hint(dec)
    _check_io("decoder", dec_src, dec.get_inputs(), _DECODER_INPUTS, "input", got)
    _check_io("decoder", dec_src, dec.get_outputs(), _DECODER_OUTPUTS, "output", got)
    dtypes = {a.name: _ORT_TYPES.get(a.type, np.float32) for a in dec.get_inputs()}
    batch_dim = _dims(next(a for a in dec.get_inputs() if a.name == "point_coords"))[0]
    return SamModels(
        encoder=enc,
        decoder=dec,
        encoder_layout=layout,
        decoder_batched=batch_dim is None,
        encoder_source=enc_src,
        decoder_source=dec_src,
        _dtypes=dtypes,
    )
