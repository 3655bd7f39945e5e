"""Reading measured data fast and writing large FRFs fast (issue 22, item 4), without losing
the file:line errors: the values against an independent parse (the csv module and Python's
float), the reader's one C pass on a clean file, the first bad row's line wherever it is,
and the JSON's shape (one array per quantity on one line, byte-stable). No test times
anything: tests/benchmarks/identification.py measures.
"""
from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from conftest import ERROR_LINE

from cvtsize.cli import app


def _clean(path, n=3000, newline="\n"):
    """A uniform record of n rows, numbers spelled several ways."""
    rng = np.random.default_rng(0)
    spell = ["{:.12g}", "{:.6e}", "{:+.9f}", "{:.3E}"]
    rows = []
    for i in range(n):
        u, y = rng.standard_normal(2)
        rows.append(f"{i / 1000:.9g},{spell[i % 4].format(u)},{spell[(i + 1) % 4].format(y)}")
    path.write_text("time_s,u,y" + newline + newline.join(rows) + newline)
    return path


def _independent(path):
    """The file parsed by the csv module and Python's float (comments and blanks skipped)."""
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if r and r[0].strip() and not r[0].startswith("#")]
    head = [c.strip() for c in rows[0]]
    vals = np.array([[float(x) for x in r] for r in rows[1:]])
    return {c: vals[:, j] for j, c in enumerate(head)}


@pytest.mark.parametrize("newline", ["\n", "\r\n"])
def test_the_values_are_what_an_independent_parse_reads(tmp_path, newline):
    from cvtsize.ident.data import read_data

    path = _clean(tmp_path / "d.csv", newline=newline)
    d = read_data(path, ["u", "y"])
    ref = _independent(path)
    assert np.array_equal(d.time, ref["time_s"])
    assert np.array_equal(d.columns["u"], ref["u"]) and np.array_equal(d.columns["y"], ref["y"])
    assert list(d.lines[:3]) == [2, 3, 4] and d.lines[-1] == 3001


def test_a_clean_file_is_read_in_one_pass_not_row_by_row(tmp_path, monkeypatch):
    """The old reader split every row in Python (3.7–6 s for the issue's 262 144 rows); the
    row-by-row path is now only for files with comments or blank lines, and for errors."""
    from cvtsize.ident import data as dio

    def row_by_row(*a, **k):
        raise AssertionError("a clean file went row by row")

    monkeypatch.setattr(dio, "_rows", row_by_row)
    monkeypatch.setattr(dio, "_parse", row_by_row)
    d = dio.read_data(_clean(tmp_path / "d.csv"), ["u", "y"])
    assert d.time.size == 3000


def _bad(tmp_path, at, text, comments=False):
    lines = _clean(tmp_path / "ok.csv").read_text().splitlines()
    if comments:                                  # a comment and a blank line early on
        lines[3:3] = ["# operator changed the gain", ""]
    lines[at - 1] = text
    p = tmp_path / "bad.csv"
    p.write_text("\n".join(lines) + "\n")
    return p


@pytest.mark.parametrize("comments", [False, True])
@pytest.mark.parametrize("text, path, fragment", [
    ("2.5,0.1,x", "row", "not numbers"),
    ("2.5,0.1", "row", "2 values for 3 columns"),
    ("2.5,0.1,0.2,0.3", "row", "4 values for 3 columns"),
    ("2.5,0.1,", "row", "not numbers"),
    ("2.5,1_0,0.2", "row", "not numbers"),            # Python's float reads 10
    ("   ", None, None),                               # a blank row is skipped
])
def test_the_first_bad_row_is_named_at_its_line(runner, tmp_path, text, path, fragment,
                                                 comments):
    at = 2345
    bad = _bad(tmp_path, at, text, comments)
    r = runner.invoke(app, ["identify", str(bad), "--input", "u", "--output", "y", "--period",
                            "0.5", "-o", str(tmp_path / "frf.csv")])
    if path is None:                               # then the time step is the error
        assert r.exit_code == 2
        m = ERROR_LINE.match(r.stderr.splitlines()[0])
        assert m and m["path"] == "time_s" and int(m["line"]) == at + 1, r.stderr
        return
    assert r.exit_code == 2, r.output
    m = ERROR_LINE.match(r.stderr.splitlines()[0])
    assert m and m["file"].endswith("bad.csv") and int(m["line"]) == at, r.stderr
    assert m["path"] == path and fragment in m["msg"]
    assert not (tmp_path / "frf.csv").exists() and "Traceback" not in r.output


def test_json_has_one_array_per_quantity_on_one_line(runner, tmp_path):
    """A 2 × 2 FRF of 1 000 lines: each per-line quantity one array on one line (indented
    JSON wrote one number per line, over 20 000 lines), the same bytes twice."""
    out = tmp_path / "exc.csv"
    r = runner.invoke(app, ["excite", "-o", str(out), "--fs", "1000", "--f0", "0.4", "--band",
                            "0.4", "400", "--input", "a", "--input", "b", "--offset", "0",
                            "--amplitude", "1", "--range", "-1", "1"])
    assert r.exit_code == 0
    d = np.genfromtxt(out, delimiter=",", names=True)
    y1, y2 = d["a"] + 0.5 * d["b"], np.roll(d["a"], 3) - d["b"]
    data = tmp_path / "m.csv"
    np.savetxt(data, np.column_stack([d["time_s"], d["a"], d["b"], y1, y2]), delimiter=",",
               fmt="%.12g", header="time_s,a,b,y1,y2", comments="")
    args = ["identify", str(data), "--excitation", str(tmp_path / "exc.json"), "--input", "a",
            "--input", "b", "--output", "y1", "--output", "y2", "-f", "json"]
    first, second = runner.invoke(app, args), runner.invoke(app, args)
    assert first.exit_code == 0 and first.stdout == second.stdout
    text = first.stdout
    assert len(text.splitlines()) < 200
    doc = json.loads(text)["results"]["identification"]
    assert doc["lines"] == 1000 and len(doc["frequency_hz"]) == 1000
    for key in ("frequency_hz", "magnitude_db", "phase_deg", "sigma_noise_db"):
        rows = [ln for ln in text.splitlines() if ln.lstrip().startswith(f'"{key}": [')]
        assert rows and all(ln.rstrip().rstrip(",").endswith("]") for ln in rows), key
    p = next(x for x in doc["pairs"] if x["output"] == "y1" and x["input"] == "b")
    assert np.allclose(p["magnitude_db"], 20 * np.log10(0.5), atol=1e-6)     # y1 = a + 0.5 b
    assert doc["pairs"][0]["sigma_nl_db"] is None                            # one realization
