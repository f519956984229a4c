"""Shared fixtures of the dataset tests: small sketches and Dask clusters started once."""

from __future__ import annotations

import pytest

pytest.importorskip("distributed")

SIZE = 128


@pytest.fixture(scope="session")
def sketch_dir(tmp_path_factory):
    """Three bundled samples at 128² plus two bad inputs (not an image, an empty file)."""
    from texsketch import samples
    from texsketch.io import load_sketch, save_image

    d = tmp_path_factory.mktemp("sketches")
    for name in ("house", "cat_face", "fish"):
        save_image(d / f"{name}.png", load_sketch(samples.load(name), max_side=SIZE))
    (d / "notes.png").write_text("this is not an image")
    (d / "empty.png").write_bytes(b"")
    return d


def _client(n):
    from texsketch.dataset import open_client

    ctx = open_client(workers=n)
    return ctx, ctx.__enter__()


@pytest.fixture(scope="session")
def client1():
    ctx, c = _client(1)
    yield c
    ctx.__exit__(None, None, None)


@pytest.fixture(scope="session")
def client2():
    ctx, c = _client(2)
    yield c
    ctx.__exit__(None, None, None)
