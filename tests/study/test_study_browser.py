"""The rating form in a real headless Chromium (Debian's chromium, driven by Playwright).

Skipped only when chromium is absent and TEXSKETCH_REQUIRE_BROWSER is unset; under
``make test`` (which installs chromium and sets the variable) these tests run.
"""

from __future__ import annotations

import csv
import os
import re
import shutil
import sqlite3
from pathlib import Path

import pytest

from study.collect import export_responses
from study.design import completion_code, load_design

CHROMIUM = os.environ.get("TEXSKETCH_CHROMIUM", "/usr/bin/chromium")
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]

pytestmark = [pytest.mark.browser, pytest.mark.slow]

if not (Path(CHROMIUM).exists() or shutil.which("chromium")):
    if os.environ.get("TEXSKETCH_REQUIRE_BROWSER"):
        raise RuntimeError(f"TEXSKETCH_REQUIRE_BROWSER is set but {CHROMIUM} is missing")
    pytest.skip("Debian chromium not installed (apt-get install chromium)",
                allow_module_level=True)


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    exe = CHROMIUM if Path(CHROMIUM).exists() else shutil.which("chromium")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, args=ARGS)
        yield b
        b.close()


def _answer_page(page, design, *, leave_out=None, keyboard=False):
    """Answer the current page; returns 'check' or 'rating'."""
    legend = page.locator("legend").first.inner_text()
    if legend == "Attention check":
        text = page.locator(".q").inner_text()
        want = re.search(r"\((\d)\)", text).group(1)
        page.check(f"#check-{want}")
        return "check"
    crits = [c["key"] for c in design["criteria"]]
    for k, c in enumerate(crits):
        if c == leave_out:
            continue
        if keyboard:
            page.focus(f"#{c}-1")
            page.keyboard.press(str(1 + (k % 5)))
        else:
            page.check(f"#{c}-{1 + (k + 2) % 5}")
    return "rating"


def _images_loaded(page):
    return page.evaluate(
        "() => Array.from(document.images).every(i => i.complete && i.naturalWidth > 0)")


def test_form_with_collector(browser, collector, study_dir):
    d = load_design(study_dir)
    page = browser.new_page()
    page.goto(collector.url + "?PROLIFIC_PID=pw-1&STUDY_ID=prolific-study&SESSION_ID=sess-9")
    page.wait_for_selector("#agree")
    assert page.evaluate("document.documentElement.dataset.collector") == "true"
    slot = int(page.evaluate("document.documentElement.dataset.slot"))
    page.click("#agree")
    page.click("#start")
    n_pages = len(d["participants"][slot]["sequence"])
    assert page.inner_text("#progress-text") == f"Page 1 of {n_pages}"
    assert page.locator("img").count() in (0, 2)

    # a missing rating blocks the page
    first = page.locator("legend").first.inner_text()
    if first != "Attention check":
        _answer_page(page, d, leave_out="sketch_fidelity")
        page.click("#next")
        assert "missing" in page.inner_text("#error")
        assert page.inner_text("#progress-text") == f"Page 1 of {n_pages}"
        assert page.locator("fieldset.missing").count() == 1
        page.focus("#sketch_fidelity-1")
        page.keyboard.press("4")  # keyboard: digits choose a rating
        assert page.is_checked("#sketch_fidelity-4")
        page.keyboard.press("Enter")  # focus moved to Next; Enter submits the page
    else:
        page.click("#next")
        assert "missing" in page.inner_text("#error")
        _answer_page(page, d)
        page.click("#next")
    for k in range(1, n_pages):
        page.wait_for_selector(f"#progress-text:text('Page {k + 1} of {n_pages}')")
        if page.locator("img").count():
            page.wait_for_function(
                "() => Array.from(document.images).every(i => i.complete)")
            assert _images_loaded(page)
        _answer_page(page, d, keyboard=(k == 2))
        page.click("#next")
    page.wait_for_selector("#completion-code")
    assert page.inner_text("#completion-code") == completion_code(d, "pw-1")
    assert "received" in page.inner_text("#status")
    page.close()

    con = sqlite3.connect(study_dir / "responses.sqlite")
    try:
        n = con.execute("SELECT COUNT(*) FROM ratings WHERE participant='pw-1'").fetchone()[0]
        sub = con.execute("SELECT slot, prolific_pid, prolific_study_id, session_id, attention_ok "
                          "FROM submissions").fetchall()
        rts = [r[0] for r in con.execute("SELECT rt_ms FROM ratings")]
        crit_rows = con.execute("SELECT criterion, COUNT(*) FROM ratings GROUP BY 1").fetchall()
    finally:
        con.close()
    assert n == len(d["items"]) * 5
    assert sub == [(slot, "pw-1", "prolific-study", "sess-9", 1)]
    assert all(rt > 0 for rt in rts)
    assert dict(crit_rows) == {c["key"]: len(d["items"]) for c in d["criteria"]}


def test_form_from_file_downloads_csv(browser, study_dir, tmp_path):
    d = load_design(study_dir)
    ctx = browser.new_context(accept_downloads=True)
    page = ctx.new_page()
    page.goto((study_dir / "index.html").as_uri() + "?participant=offline%207&slot=2")
    page.wait_for_selector("#agree")
    assert page.evaluate("document.documentElement.dataset.collector") == "false"
    assert page.evaluate("document.documentElement.dataset.slot") == "2"
    page.click("#agree")
    page.click("#start")
    n_pages = len(d["participants"][2]["sequence"])
    for k in range(n_pages):
        page.wait_for_selector(f"#progress-text:text('Page {k + 1} of {n_pages}')")
        if page.locator("img").count():
            page.wait_for_function("() => Array.from(document.images).every(i => i.complete)")
            assert _images_loaded(page)  # images resolve relative to STUDY_DIR
        _answer_page(page, d)
        if k == n_pages - 1:
            with page.expect_download() as dl:
                page.click("#next")
        else:
            page.click("#next")
    path = tmp_path / "download.csv"
    dl.value.save_as(path)
    # without a collector nobody has accepted the responses: no completion code
    assert page.locator("#completion-code").count() == 0
    assert "completion code" in page.inner_text("#no-code")
    assert completion_code(d, "offline_7") not in page.content()
    assert d["completion_secret"] not in page.content()
    ctx.close()
    rows = list(csv.DictReader(path.read_text().splitlines()))
    ratings = [r for r in rows if r["criterion"] != "attention"]
    assert len(ratings) == len(d["items"]) * 5
    assert {r["participant"] for r in rows} == {"offline_7"}  # mapped to the allowed set
    # the downloaded file is accepted by `study export --include`
    out = tmp_path / "responses.csv"
    assert export_responses(study_dir, out, include=[path]) == len(d["items"]) * 5


def test_form_on_a_static_host_has_no_collector(browser, study_dir):
    import functools
    import threading
    from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer

    class Quiet(SimpleHTTPRequestHandler):
        def log_message(self, *a):
            pass

    srv = ThreadingHTTPServer(("127.0.0.1", 0),
                              functools.partial(Quiet, directory=str(study_dir)))
    t = threading.Thread(target=srv.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
    t.start()
    try:
        page = browser.new_page()
        page.goto(f"http://127.0.0.1:{srv.server_address[1]}/index.html?PROLIFIC_PID=static1")
        page.wait_for_selector("#agree")
        assert page.evaluate("document.documentElement.dataset.collector") == "false"
        page.click("#agree")
        page.click("#start")
        if page.locator("img").count():
            page.wait_for_function("() => Array.from(document.images).every(i => i.complete)")
            assert _images_loaded(page)
        page.close()
    finally:
        srv.shutdown()
        srv.server_close()
        t.join(5)


def _fill_form(page, design, url, rng):
    """One participant: consent, every page answered (ratings drawn from ``rng``), the
    completion code shown."""
    page.goto(url)
    page.wait_for_selector("#agree")
    page.click("#agree")
    page.click("#start")
    slot = int(page.evaluate("document.documentElement.dataset.slot"))
    n_pages = len(design["participants"][slot]["sequence"])
    for k in range(n_pages):
        page.wait_for_selector(f"#progress-text:text('Page {k + 1} of {n_pages}')")
        if page.locator("legend").first.inner_text() == "Attention check":
            _answer_page(page, design)
        else:
            for c in design["criteria"]:
                page.check(f"#{c['key']}-{rng.integers(1, 6)}")
        page.click("#next")
    page.wait_for_selector("#completion-code")
    return page.inner_text("#completion-code")


def test_real_study_design_serve_three_participants_export_notebook(browser, tmp_path):
    """The documented real-study path end to end (#25): ``study design``, ``study serve``
    (its own process), three participants in Chromium, ``study export``, then notebook 06
    on the export: its label says 'Responses', never SIMULATED, and its numbers are the
    export's."""
    import subprocess
    import sys

    import nbformat
    import numpy as np
    import pandas as pd
    from nbclient import NotebookClient

    from study.cli import main as study_main
    from texsketch import colorize, load_sketch, samples
    from texsketch.io import save_image

    names = ("house", "fish")
    dirs = {m: tmp_path / m.lower() for m in ("sketches", "Ours", "SketchDeco",
                                              "ColorizeDiffusionXL")}
    for k, n in enumerate(names):
        sk = load_sketch(samples.load(n), max_side=96)
        save_image(dirs["sketches"] / f"{n}.png", (sk * 255).astype(np.uint8))
        save_image(dirs["Ours"] / f"{n}.png", colorize(sk, category=n).image)
        for j, m in enumerate(("SketchDeco", "ColorizeDiffusionXL")):  # stand-ins
            save_image(dirs[m] / f"{n}.png", np.full((96, 96, 3), 60 + 50 * j + 20 * k,
                                                     np.uint8))
    study_dir = tmp_path / "study1"
    methods = [f"--method={m}={dirs[m]}" for m in ("ColorizeDiffusionXL", "SketchDeco", "Ours")]
    assert study_main(["design", "--sketches", str(dirs["sketches"]), *methods,
                       "--samples", "2", "--participants", "3", "--attention-checks", "1",
                       "--seed", "1", "-o", str(study_dir)]) == 0
    design = load_design(study_dir)
    srv = subprocess.Popen([sys.executable, "-m", "study", "serve", str(study_dir),
                            "--port", "0", "--quiet"], stdout=subprocess.PIPE, text=True)
    try:
        line = srv.stdout.readline()  # "serving ... at http://127.0.0.1:PORT/ (Ctrl-C stops)"
        url = re.search(r"(http://\S+/)", line).group(1)
        codes = {}
        rng = np.random.default_rng(25)
        for pid in ("pp-1", "pp-2", "pp-3"):
            page = browser.new_page()
            codes[pid] = _fill_form(page, design, f"{url}?PROLIFIC_PID={pid}&STUDY_ID=s1", rng)
            page.close()
    finally:
        srv.terminate()
        srv.wait(10)
        srv.stdout.close()
    assert codes == {p: completion_code(design, p) for p in codes}
    out = tmp_path / "responses.csv"
    assert study_main(["export", str(study_dir), "-o", str(out)]) == 0
    df = pd.read_csv(out)
    assert sorted(df["participant"].unique()) == ["pp-1", "pp-2", "pp-3"]
    assert set(df["source"]) == {"collected"} and len(df) == 3 * len(design["items"]) * 5

    nb = nbformat.read(Path(__file__).parents[2] / "notebooks" / "06_user_study.ipynb", 4)
    cell = next(c for c in nb.cells if "RESPONSES = None" in c.source)
    cell.source = cell.source.replace("RESPONSES = None", f"RESPONSES = {str(out)!r}")
    NotebookClient(nb, timeout=120, resources={"metadata": {"path": str(tmp_path)}}).execute()
    text = "\n".join(str(o.get("data", {}).get("text/markdown", "")) + str(o.get("text", ""))
                     for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    assert "SIMULATED" not in text
    assert f"**Responses** from `{out}`: 3 participants (3 analysed), 2 samples" in text
    assert (tmp_path / "out" / "bars.png").stat().st_size > 0
    mean_ours = df[(df["method"] == "Ours") & (df["criterion"] == "sketch_fidelity")]["rating"]
    assert f"{mean_ours.mean():.2f}" in text  # the table shows the export's own means
