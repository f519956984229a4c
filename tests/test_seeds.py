"""One seed path (#20 item 2): every entry point checks, splits and derives seeds alike.

``colorize``, ``generate``, ``stylize`` and ``plan_colors`` take a NumPy integer as the
same seed as the Python ``int`` (byte-identical output) and refuse the same bad seeds
with the same one-line message; the splits are the documented ``SeedSequence`` states.
"""

import numpy as np
import pytest

import texsketch
from texsketch import samples
from texsketch.errors import InputError
from texsketch.io import load_sketch, save_image
from texsketch.seeds import MAX_SEED, SEED_MASK, check_seed, derive_seed, split_seed
from texsketch.stylization import shader_seeds

BAD = [(-1, "got -1"), (2**70, "below 2**63, got 1180591620717411303424"), (True, "got True"),
       (3.0, "got 3.0"), ("3", "got '3'"), (np.float64(3), "got np.float64(3.0)")]


@pytest.fixture(scope="module")
def small():
    sketch = load_sketch(samples.load("fish"), max_side=48)
    regions = texsketch.segment(sketch)
    plan = texsketch.plan_colors(sketch, regions, seed=1)
    fields = texsketch.describe(regions, seed=1)
    return sketch, regions, plan, fields


def _colorize(seed, small):
    return texsketch.colorize(small[0], seed=seed, input_id="fish").image


def _plan(seed, small):
    return np.array([c.hsl for c in texsketch.plan_colors(small[0], small[1], seed=seed)])


def _stylize(seed, small):
    return texsketch.stylize(small[1], small[2], small[3], "base", seed=seed).rgb


ENTRY_POINTS = {"colorize": _colorize, "plan_colors": _plan, "stylize": _stylize}


@pytest.mark.parametrize("entry", list(ENTRY_POINTS))
def test_numpy_integers_are_the_same_seed(entry, small):
    run = ENTRY_POINTS[entry]
    want = run(3, small)
    for seed in (np.int64(3), np.uint8(3), np.int32(3)):
        assert np.array_equal(run(seed, small), want), (entry, type(seed))
    assert not np.array_equal(run(4, small), want)  # the seed matters at all


@pytest.mark.parametrize("entry", list(ENTRY_POINTS))
@pytest.mark.parametrize(("seed", "message"), BAD, ids=[repr(b) for b, _ in BAD])
def test_bad_seeds_are_refused_alike(entry, seed, message, small):
    with pytest.raises(InputError, match=r"^seed: expected a non-negative integer") as e:
        ENTRY_POINTS[entry](seed, small)
    assert str(e.value).endswith(message)


@pytest.fixture(scope="module")
def two_files(tmp_path_factory):
    root = tmp_path_factory.mktemp("seed_in")
    paths = []
    for name in ("fish", "house"):
        paths.append(save_image(root / f"{name}.png",
                                load_sketch(samples.load(name), max_side=40)))
    return paths


def test_generate_takes_and_refuses_the_same_seeds(two_files, tmp_path):
    pytest.importorskip("distributed")
    pq = pytest.importorskip("pyarrow.parquet")
    from texsketch.dataset import generate, open_client

    for seed, message in BAD:  # refused before any cluster or folder
        with pytest.raises(InputError, match=r"^seed: expected a non-negative integer") as e:
            generate(two_files, tmp_path / "bad", seed=seed, progress=False)
        assert str(e.value).endswith(message)
    assert not (tmp_path / "bad").exists()

    def run(seed, name, client):
        out = tmp_path / name
        generate(two_files, out, styles="cel", seed=seed, client=client, progress=False)
        rows = sorted(pq.read_table(out / "manifest.parquet").to_pylist(),
                      key=lambda r: r["output_id"])
        images = [p.read_bytes() for p in sorted(out.rglob("*.png"))]
        return [r["seed"] for r in rows], images

    with open_client(workers=1) as client:
        seeds_int, bytes_int = run(3, "int", client)
        seeds_np, bytes_np = run(np.int64(3), "np", client)
    assert len(bytes_int) >= 2 and bytes_int == bytes_np
    assert seeds_int == seeds_np == [derive_seed(3, f"{p.parent.name}/{p.stem}", "cel", 0)
                                     for p in two_files]


def test_derive_seed_checks_like_check_seed():
    assert derive_seed(np.int64(7), "a") == derive_seed(7, "a")
    assert derive_seed(MAX_SEED, "a") >= 0
    for seed, message in BAD:
        with pytest.raises(InputError) as a:
            derive_seed(seed, "a")
        with pytest.raises(InputError) as b:
            check_seed(seed)
        assert str(a.value) == str(b.value) and str(a.value).endswith(message)


def test_splits_are_the_documented_seed_sequence_states(small):
    """An independent reference: SeedSequence's state words, masked to 31 bits."""
    state = np.random.SeedSequence(12345).generate_state(3)
    assert split_seed(12345, 3) == tuple(int(w) & SEED_MASK for w in state)
    words = np.random.SeedSequence([9, 0x5EED]).generate_state(9)  # 9 shader components
    assert list(shader_seeds(9).values()) == [int(w) & SEED_MASK for w in words]
    r = texsketch.colorize(small[0], seed=2, input_id="x")
    s_color, s_light, s_shader = (int(w) & SEED_MASK for w in np.random.SeedSequence(
        derive_seed(2, "x")).generate_state(3))
    assert r.provenance["stage_seeds"] == {"colors": s_color, "light": s_light,
                                           "shader": s_shader}
