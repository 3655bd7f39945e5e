"""cvtsize.machine.cores: the cores this process may run on — its CPU affinity, which a
container or ``taskset`` limits below the machine's count — else the machine's count."""
from __future__ import annotations

import os

import pytest

from cvtsize import machine


def test_the_cores_are_this_process_s_affinity():
    if not hasattr(os, "sched_getaffinity"):
        pytest.skip("no CPU affinity on this platform")
    assert machine.cores() == len(os.sched_getaffinity(0))


@pytest.mark.parametrize("error", [AttributeError, OSError])
def test_without_an_affinity_the_machine_s_count_at_least_one(monkeypatch, error):
    def refused(pid):
        raise error("no affinity here")

    monkeypatch.setattr(os, "sched_getaffinity", refused, raising=False)
    monkeypatch.setattr(os, "cpu_count", lambda: 3)
    assert machine.cores() == 3
    monkeypatch.setattr(os, "cpu_count", lambda: None)      # the count is unknown
    assert machine.cores() == 1


def test_every_count_of_cores_in_the_package_is_this_one():
    """One answer to "how many cores": the commands' workers, the studies' and the
    simulation's threads ask cvtsize.machine, nobody reads the affinity themselves."""
    from conftest import ROOT

    readers = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "cvtsize").rglob("*.py")
                     if "sched_getaffinity" in p.read_text(encoding="utf-8"))
    assert readers == ["cvtsize/machine.py"]
