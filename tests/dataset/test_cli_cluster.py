"""``texsketch generate`` on the command line, and the batch-cluster option mapping."""

from __future__ import annotations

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
    assert "--nworkers 2" in s and "--nthreads 2" in s  # 4 cores shared by 2 processes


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
    assert "empty.png: the file is empty" in err and "Dask dashboard at" in err
    assert len(list((tmp_path / "d" / "color" / "watercolor").rglob("*.png"))) == 2


def test_missing_dist_extra_is_one_clear_message(monkeypatch, tmp_path, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails as if not installed
    assert main(["generate", str(tmp_path), "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "needs distributed: pip install 'texsketch[dist]'" in err
