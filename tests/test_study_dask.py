"""A study on a real Dask cluster (issue 21 item 5): `cvtsize sweep --scheduler` on a
distributed.LocalCluster this test starts and closes, rows identical to the local run."""
from __future__ import annotations

import pytest

from studyfiles import base_spec, study_file

from cvtsize.cli import app


def test_a_sweep_on_a_dask_cluster_gives_the_local_rows(runner, tmp_path):
    distributed = pytest.importorskip("distributed")
    from cvtsize.study import rows

    base_spec(tmp_path)
    study = study_file(tmp_path, """
        method: montecarlo
        samples: 6
        seed: 4
        vary:
          load.power: {uniform: [25 kW, 45 kW]}
          clamping.c_s: {uniform: [0.2, 0.4]}
        """)
    local = tmp_path / "local.csv"
    r = runner.invoke(app, ["sweep", str(study), "-o", str(local), "--workers", "1"])
    assert r.exit_code == 0, r.stderr
    # threads, not processes: a process cluster costs ~20 s to start on this machine (its
    # workers import cvtsize); the scheduler, the workers and the TCP comms are the real ones
    with distributed.LocalCluster(host="127.0.0.1", processes=False, protocol="tcp",
                                  n_workers=2, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        remote = tmp_path / "remote.parquet"
        r = runner.invoke(app, ["sweep", str(study), "-o", str(remote), "--scheduler",
                                cluster.scheduler_address, "-f", "json"])
        assert r.exit_code == 0, r.stderr
    got, want = rows.read(remote), rows.read(local)
    assert [g["design"] for g in got] == list(range(6))
    assert got == want
    assert all(g["status"] == "ok" for g in got)
