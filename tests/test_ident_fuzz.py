"""Hostile excitation descriptions and data files for `cvtsize identify` (issue 24, item 3:
the IndexError and KeyError that were exit 3): hypothesis mutates one value of a valid
description — deletes it, changes its type, puts it out of range — or one cell or header of
the data, and every mutant must exit 0, 1 or 2, never 3, with no traceback, and a 2 must
name the file and line (or the option) it is about. The regression cases the issue found
are tests/test_ident_claims.py's (and the OverflowError of a line number of 10**30 this
search found); this keeps the classes around them covered. 40 cases each in the normal run;
CVTSIZE_IDENT_FUZZ=500 for a longer search by hand.
"""
from __future__ import annotations

import json
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import ERROR_LINE

from cvtsize.cli import app

EXAMPLES = int(os.environ.get("CVTSIZE_IDENT_FUZZ", "40"))   # cases per test (more by hand)
BAD_VALUES = [None, True, "x", "", -1, 0, 1, 2.5, -3.7, 1e308, -1e308, 10 ** 30, [], {}, [1],
              {"a": 1}]


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    from cvtsize.ident import multisine as ms

    x = ms.design(ms.Design(1000, 10, (10, 200), kind="odd-random", inputs=("u",), periods=2,
                            realizations=2, offset=0, amplitude=1, limits=(-1, 1), seed=1))
    folder = tmp_path_factory.mktemp("fuzz")
    N = x.design.samples_per_period
    u = x.signals[:, 0]
    f = np.fft.rfftfreq(N, 1e-3)
    y = np.fft.irfft(np.fft.rfft(u.reshape(-1, N), axis=1) / (1 + 1j * f / 30), n=N).ravel()
    t = np.arange(u.size) / 1000
    data = folder / "d.csv"
    np.savetxt(data, np.column_stack([t, u, y]), fmt="%.12g", delimiter=",",
               header="time_s,u,y", comments="")
    return folder, data, x.description()


def _paths(desc):
    """Every place a mutation can go: top-level keys, list elements, segment and input keys."""
    out = [(k,) for k in desc]
    for key in ("lines", "detection_lines"):
        out += [(key, j) for j in (0, 1, 2, -1)[:len(desc[key])]]
    for j, s in enumerate(desc["segments"]):
        out += [("segments", j)] + [("segments", j, k) for k in s]
    out += [("inputs", 0), ("inputs", 0, "name")]
    return out


def _mutate(desc, path, how, value):
    d = json.loads(json.dumps(desc))
    parent = d
    for p in path[:-1]:
        parent = parent[p]
    last = path[-1]
    if how == "delete":
        if isinstance(parent, dict):
            parent.pop(last, None)
        elif parent:
            parent.pop(last)
    else:
        parent[last] = value
    return d


def _ok(r, files):
    assert r.exit_code in (0, 1, 2), (r.exit_code, r.output)
    assert "Traceback" not in r.output and "internal error" not in r.output, r.output
    if r.exit_code == 2:
        first = r.stderr.strip().splitlines()[0]
        m = ERROR_LINE.match(first)
        assert (m and any(m["file"].endswith(f) for f in files)) or \
            first.startswith("cvtsize identify: "), first


@settings(max_examples=EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_a_mutated_description_is_never_exit_3(runner, case, data):
    folder, csv, desc = case
    path = data.draw(st.sampled_from(_paths(desc)))
    how = data.draw(st.sampled_from(["delete", "set"]))
    value = data.draw(st.sampled_from(BAD_VALUES + [desc["samples_per_period"] // 2,
                                                    desc["samples_per_period"]]))
    bad = folder / "bad.json"
    bad.write_text(json.dumps(_mutate(desc, path, how, value), indent=1) + "\n")
    r = runner.invoke(app, ["identify", str(csv), "--excitation", str(bad), "--input", "u",
                            "--output", "y"])
    _ok(r, ("bad.json", "d.csv"))


@settings(max_examples=EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(row=st.integers(0, 400), col=st.integers(0, 2),
       text=st.sampled_from(["", " ", "x", "1_0", "nan", "inf", "1e999", "0x10", "1,2", "#",
                             "u", "time_s", "١", "1e-400", "--1", "1.2.3", "\t"]))
def test_a_mutated_data_file_is_never_exit_3(runner, case, row, col, text):
    folder, csv, desc = case
    lines = csv.read_text().splitlines()
    cells = lines[row].split(",")
    cells[col] = text
    lines[row] = ",".join(cells)
    bad = folder / "bad.csv"
    bad.write_text("\n".join(lines) + "\n")
    (folder / "good.json").write_text(json.dumps(desc) + "\n")
    r = runner.invoke(app, ["identify", str(bad), "--excitation", str(folder / "good.json"),
                            "--input", "u", "--output", "y"])
    _ok(r, ("bad.csv", "good.json"))
