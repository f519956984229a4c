"""``texsketch describe``: field PNGs and the .npz match the library's describe()."""

import json

import numpy as np
from PIL import Image

from texsketch import samples
from texsketch.cli import main
from texsketch.geometry import describe
from texsketch.io import load_sketch, save_image
from texsketch.segmentation import segment

PNGS = ("dist", "dist_global", "dist_interior", "curv", "shadow", "dir")


def test_describe_writes_pngs_and_npz_equal_to_the_library(tmp_path, capsys):
    src = save_image(tmp_path / "fish.png", samples.load("fish"))
    out = tmp_path / "out"
    assert main(["describe", str(src), "-o", str(out), "--seed", "5"]) == 0
    assert "fish.png:" in capsys.readouterr().out
    regions = segment(load_sketch(src))
    ref = describe(regions, seed=5)
    u8 = ref.to_uint8()
    for key in PNGS:
        with Image.open(out / f"fish_{key}.png") as im:
            np.testing.assert_array_equal(np.asarray(im), u8[key], key)
    with np.load(out / "fish_fields.npz") as z:
        for key in (
            "dist",
            "dist_global",
            "dist_interior",
            "distance",
            "curv",
            "shadow",
            "dir",
            "nearest",
        ):
            np.testing.assert_array_equal(z[key], getattr(ref, key), key)
        np.testing.assert_array_equal(z["labels"], regions.labels)
        assert float(z["light_angle"]) == ref.light_angle
        params = json.loads(str(z["params"]))
    assert params["seed"] == 5 and params["nearest"] == "edt"
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temporary files left


def test_describe_options_are_passed_on(tmp_path):
    src = save_image(tmp_path / "tree.png", samples.load("tree"))
    out = tmp_path / "o"
    args = [
        "describe",
        str(src),
        "-o",
        str(out),
        "--light-angle",
        "1.25",
        "--nearest",
        "jfa",
        "--sigma",
        "30",
        "--blur",
        "3",
        "--ring-radius",
        "5",
    ]
    assert main(args) == 0
    with np.load(out / "tree_fields.npz") as z:
        params = json.loads(str(z["params"]))
        assert float(z["light_angle"]) == 1.25
    assert params["nearest"] == "jfa" and params["sigma"] == 30.0 and params["blur"] == 3
    assert params["ring_radius"] == 5.0 and params["gamma"] == 0.5  # defaults untouched


def test_describe_bad_input_and_bad_option_exit_2(tmp_path, capsys):
    (tmp_path / "bad.png").write_text("not an image")
    assert main(["describe", str(tmp_path / "bad.png"), "-o", str(tmp_path / "o")]) == 2
    src = save_image(tmp_path / "fish.png", samples.load("fish"))
    assert main(["describe", str(src), "-o", str(tmp_path / "o"), "--blur", "4"]) == 2
    err = capsys.readouterr().err
    assert "bad.png" in err and "blur" in err and "Traceback" not in err
