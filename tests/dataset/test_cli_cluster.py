"""``texsketch generate`` on the command line, and the batch-cluster option mapping."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys

import pytest

from texsketch.cli import main
from texsketch.dataset import make_cluster
from texsketch.errors import InputError

pytest.importorskip("dask_jobqueue")


def _script(kind, **kw):
    cluster = make_cluster(kind, **kw)
    try:
        return cluster.job_script()
    finally:
        cluster.close()


def test_slurm_options_map_to_the_job_script():
    s = _script("slurm", cores=8, memory="16GB", queue="cpu", account="proj42",
                walltime="02:00:00", job_directives=["--gres=tmp:10G"],
                prologue=["source ~/venv/bin/activate"])
    for line in ("#SBATCH -p cpu", "#SBATCH -A proj42", "#SBATCH --cpus-per-task=8",
                 "#SBATCH -t 02:00:00", "#SBATCH --gres=tmp:10G", "#SBATCH --mem=15G",
                 "export OMP_NUM_THREADS=1", "export OPENBLAS_NUM_THREADS=1",
                 "source ~/venv/bin/activate"):
        assert line in s, line
    assert "--nthreads 1" in s and "--nworkers 8" in s  # 8 single-threaded workers per job


def test_pbs_options_map_to_the_job_script():
    s = _script("pbs", cores=4, memory="8GB", processes=2, queue="workq", account="proj42",
                walltime="01:00:00")
    for line in ("#PBS -q workq", "#PBS -A proj42", "#PBS -l walltime=01:00:00",
                 "ncpus=4", "export MKL_NUM_THREADS=1"):
        assert line in s, line
    # 4 cores asked for, 2 single-threaded workers (as documented; it was --nthreads 2)
    assert "select=1:ncpus=4:mem=7630MB" in s
    assert "--nworkers 2" in s and "--nthreads 1 " in s and "--nthreads 2" not in s


def test_fewer_processes_than_cores_keeps_workers_single_threaded():
    s = _script("slurm", cores=8, processes=2, memory="16GB")
    assert "#SBATCH --cpus-per-task=8" in s and "#SBATCH --mem=15G" in s
    assert "--nworkers 2" in s and "--nthreads 1 " in s and "--memory-limit 7.45GiB" in s


def _profiler(dask_worker):
    import dask

    return (dask.config.get("distributed.worker.profile.enabled"),
            sorted(k for k in dask_worker.periodic_callbacks if k.startswith("profile")))


def test_workers_run_without_the_dask_profiler(client1):
    """Its per-second history grew each worker's memory for 17 minutes (#23 part 3)."""
    assert list(client1.run(_profiler).values()) == [(False, [])]  # a local cluster's worker
    s = _script("slurm", cores=2)  # a batch worker, from its job script's environment
    line = next(x for x in s.splitlines() if "PROFILE" in x)
    assert line == "export DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False"
    name, value = line.removeprefix("export ").split("=")
    code = "import dask, distributed; print(dask.config.get('distributed.worker.profile.enabled'))"
    out = subprocess.run([sys.executable, "-c", code], env={**os.environ, name: value},
                         capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def _malloc_env():
    return os.environ.get("MALLOC_TRIM_THRESHOLD_")


def test_local_workers_keep_glibcs_own_malloc_thresholds(client1):
    """Dask's MALLOC_TRIM_THRESHOLD_=65536 doubled the CPU per output (fresh mmaps)."""
    import dask

    assert dask.config.get("distributed.nanny.pre-spawn-environ")["MALLOC_TRIM_THRESHOLD_"] \
        == 65536  # Dask's default, which texsketch's local workers drop
    assert list(client1.run(_malloc_env).values()) == [None]


def test_cluster_option_errors():
    with pytest.raises(InputError, match="unknown 'sge'"):
        make_cluster("sge")
    with pytest.raises(InputError, match="exceeds"):
        make_cluster("slurm", cores=2, processes=4)


def test_cli_prints_the_job_script(capsys, tmp_path):
    code = main(["generate", str(tmp_path), "-o", str(tmp_path / "out"), "--cluster", "slurm",
                 "--cluster-cores", "4", "--cluster-memory", "8GB", "--cluster-queue", "short",
                 "--cluster-walltime", "00:30:00", "--print-job-script"])
    out = capsys.readouterr().out
    assert code == 0 and "#SBATCH -p short" in out and "#SBATCH -t 00:30:00" in out


def test_the_helps_directive_example_works_as_written(capsys, tmp_path):
    from texsketch.cli import build_parser

    help_text = build_parser("generate")._subparsers._group_actions[0].choices[
        "generate"].format_help()
    assert "--cluster-directive --gres=tmp:10G" in " ".join(help_text.split())
    code = main(["generate", str(tmp_path), "-o", str(tmp_path / "out"), "--cluster", "slurm",
                 "--cluster-directive", "--gres=tmp:10G", "--cluster-directive=--exclusive",
                 "--cluster-prologue", "-x", "--print-job-script"])
    out = capsys.readouterr().out
    assert code == 0 and "#SBATCH --gres=tmp:10G" in out and "#SBATCH --exclusive" in out
    # a forgotten value is still argparse's error, not a directive '-o'
    with pytest.raises(SystemExit):
        main(["generate", str(tmp_path), "--cluster", "slurm", "--cluster-directive",
              "-o", str(tmp_path / "out")])
    assert "expected one argument" in capsys.readouterr().err


def _fake_batch_system(folder, submit="sbatch", cancel="scancel"):
    """A batch system that accepts every job and never starts one (a full queue)."""
    folder.mkdir()
    for name, text in ((submit, "echo 'Submitted batch job 4242'"), (cancel, "true")):
        (folder / name).write_text(f"#!/bin/sh\n{text}\n")
        (folder / name).chmod(0o755)
    return folder


def test_slurm_without_sbatch_is_one_line(monkeypatch, sketch_dir, tmp_path, capsys):
    monkeypatch.setenv("PATH", str(tmp_path))  # no sbatch here
    code = main(["generate", str(sketch_dir / "house.png"), "-o", str(tmp_path / "d"),
                 "--cluster", "slurm"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert "--cluster slurm: 'sbatch' is not on the PATH" in err


def test_cluster_timeout_when_no_worker_appears(monkeypatch, sketch_dir, tmp_path, capsys):
    bin_dir = _fake_batch_system(tmp_path / "bin")
    monkeypatch.setenv("PATH", f"{bin_dir}:/usr/bin:/bin")
    code = main(["generate", str(sketch_dir / "house.png"), "-o", str(tmp_path / "d"),
                 "--cluster", "slurm", "--cluster-timeout", "1.5"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert "--cluster slurm: no worker joined within 1.5 s" in err
    assert not (tmp_path / "d" / "manifest.parquet").exists()


def test_dashboard_link_only_when_the_scheduler_serves_one(client1):
    import http.server
    import threading

    from texsketch.dataset._cluster import dashboard_link

    class Page(http.server.BaseHTTPRequestHandler):
        def do_GET(self):  # noqa: N802 - the http.server name
            code = 200 if self.path == "/status" else 404
            self.send_response(code)
            self.end_headers()
            self.wfile.write(b"<title>Dask: Status</title>")

        def log_message(self, *args):
            pass

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Page)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        class Served:
            dashboard_link = f"http://127.0.0.1:{server.server_port}/status"

        class NotServed:
            dashboard_link = f"http://127.0.0.1:{server.server_port}/none"

        assert dashboard_link(Served()) == Served.dashboard_link
        assert dashboard_link(NotServed()) is None
    finally:
        server.shutdown()
        server.server_close()
    # Dask's HTTP server without bokeh answers /status with "Dask needs bokeh": no link
    import importlib.util

    has_bokeh = importlib.util.find_spec("bokeh") is not None
    assert (dashboard_link(client1) is not None) == has_bokeh


def test_cli_errors_are_one_line(capsys, tmp_path):
    assert main(["generate", str(tmp_path / "nowhere"), "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "nowhere: no such file or folder" in err
    assert main(["generate", str(tmp_path), "-o", str(tmp_path / "o"), "--workers", "2",
                 "--scheduler", "tcp://127.0.0.1:1"]) == 2
    assert "choose one way to run" in capsys.readouterr().err


def test_cli_run_end_to_end(sketch_dir, tmp_path, capsys, client1):
    from .conftest import SIZE

    address = client1.scheduler.address  # an existing cluster: no start-up cost
    code = main(["generate", str(sketch_dir / "house.png"), str(sketch_dir / "empty.png"),
                 "-o", str(tmp_path / "d"), "--styles", "base,watercolor", "--variants", "2",
                 "--size", str(SIZE), "--scheduler", address, "--seed", "3"])
    err = capsys.readouterr().err
    assert code == 0
    assert "1 done, 0 skipped, 1 failed of 2 inputs; 4 outputs" in err
    assert "empty.png: the file is empty" in err
    # the scheduler serves a dashboard only with bokeh (not installed here: no link printed)
    assert ("Dask dashboard at" in err) == (importlib.util.find_spec("bokeh") is not None)
    assert len(list((tmp_path / "d" / "color" / "watercolor").rglob("*.png"))) == 2


def test_missing_dist_extra_is_one_clear_message(monkeypatch, tmp_path, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails as if not installed
    assert main(["generate", str(tmp_path), "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "needs distributed: pip install 'texsketch[dist]'" in err


def test_cli_style_options_reach_every_output(sketch_dir, tmp_path, capsys, client1):
    """``--stroke-length`` / ``--sigma`` (the options colorize has, from the same Style
    declarations) change each --styles preset as ``generate(stroke_length=, sigma=)`` does."""
    from texsketch.dataset import generate

    from .conftest import SIZE

    address = client1.scheduler.address
    common = dict(styles="base,pencil", size=SIZE, seed=3, progress=False)

    def colored(root):
        return {p.relative_to(root).as_posix(): p.read_bytes()
                for p in sorted((root / "color").rglob("*.png"))}

    generate([sketch_dir / "house.png"], tmp_path / "lib", client=client1, **common,
             stroke_length=12.0, sigma=30.0)
    generate([sketch_dir / "house.png"], tmp_path / "plain", client=client1, **common)
    code = main(["generate", str(sketch_dir / "house.png"), "-o", str(tmp_path / "cli"),
                 "--styles", "base,pencil", "--size", str(SIZE), "--seed", "3",
                 "--scheduler", address, "--stroke-length", "12", "--sigma", "30"])
    err = capsys.readouterr().err
    assert code == 0, err
    cli, lib, plain = (colored(tmp_path / d) for d in ("cli", "lib", "plain"))
    assert len(cli) == 2 and cli == lib
    assert all(cli[k] != plain[k] for k in cli)  # the options changed every style's output
    assert main(["generate", str(sketch_dir / "house.png"), "-o", str(tmp_path / "bad"),
                 "--stroke-length", "-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "must be in [0, 512], got -1.0" in err, err
    assert not (tmp_path / "bad").exists()
