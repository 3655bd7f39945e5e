"""report/pipetable.py writes the markdown pipe tables without tabulate (issue 22: tabulate's
per-cell type inference was most of a markdown report's time).  The judge is tabulate itself:
``tabulate(rows, headers, tablefmt="github", disable_numparse=True)`` — what md_table called
before — on every table of the bundled specs and on random tables (hypothesis), with and
without wcwidth's wide-character measure; where the writer declines (None), md_table calls
tabulate, and the writer must not decline the bundled tables."""
from __future__ import annotations

import types
import unicodedata

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tabulate import tabulate

from conftest import ROOT, SPEC

from cvtsize.report import pipetable
from cvtsize.report.markdown import md_table
from cvtsize.report.tables import Table


def _escaped(t: Table):
    return ([str(h).replace("|", "\\|") for h in t.headers],
            [[str(c).replace("|", "\\|") for c in r] for r in t.rows])


def _tabulate(t: Table) -> str:
    headers, rows = _escaped(t)
    return tabulate(rows, headers=headers, tablefmt="github", disable_numparse=True)


@pytest.fixture(scope="module")
def tables(tmp_path_factory):
    """Every table the markdown report and `check -f markdown` print for the bundled specs
    (the reference one without its drive cycle) and the two starters of `cvtsize init`."""
    from conftest import CliRunner

    from cvtsize.cli import app
    from cvtsize.pipeline import run
    from cvtsize.results import Outcome
    from cvtsize.report.tables import checks_table, provenance_table, stage_tables, \
        summary_table
    from cvtsize.spec import load_spec

    tmp = tmp_path_factory.mktemp("starters")
    specs = [SPEC, ROOT / "specs" / "cs-pto-thesis-gains.yaml", ROOT / "specs" / "scvt-truck.yaml"]
    for layout in ("pto", "scvt"):
        specs.append(tmp / f"{layout}.yaml")
        assert CliRunner().invoke(app, ["init", str(specs[-1]), "--layout", layout]).exit_code == 0
    out, outcomes = [], []
    for spec in specs:
        r = run(load_spec(spec))
        outcomes.append(Outcome(str(spec), r))
        out += [t for s in r.stages for t in stage_tables(s)]
        out += [checks_table(r), provenance_table(r)]
    return out + [summary_table(outcomes)]


def test_every_bundled_table_is_written_as_tabulate_writes_it(tables):
    assert len(tables) > 50
    for t in tables:
        assert pipetable.pipe_table(*_escaped(t)) is not None, t.title   # not left to tabulate
        assert md_table(t) == _tabulate(t), t.title


_CELL = st.one_of(
    st.text(alphabet="abcXYZ019.,-–+e[]/%·κΨ\u0307 |\t\u00a0", min_size=0, max_size=14),
    st.sampled_from(["nan", "-nan", "inf", "–", "", " ", "True", "False", "None", "1,000",
                     "0x1F", "1e5", "-0", "  12.5  ", "宽字", "\\|", "a|b"]),
    st.floats(allow_nan=True).map(repr),
    st.integers(-10**12, 10**12).map(str),
    st.floats(-1e6, 1e6).map(lambda x: f"{x:.3f}"),
)


@settings(max_examples=300, deadline=None)
@given(data=st.data(), n=st.integers(1, 5))
def test_a_random_table_is_written_as_tabulate_writes_it(data, n):
    """Words, numbers and number-like text (tabulate would align numbers right: here its
    number parsing is off), spaces around and inside, pipes, tabs, non-breaking spaces,
    rows shorter or longer than the headers, no rows."""
    headers = data.draw(st.lists(_CELL, min_size=n, max_size=n))
    rows = data.draw(st.lists(st.lists(_CELL, min_size=max(1, n - 2), max_size=n + 1),
                              max_size=6))
    t = Table("", headers, rows)
    assert md_table(t) == _tabulate(t)


def _wcswidth(s: str) -> int:
    """A stand-in for wcwidth.wcswidth: East Asian wide characters two columns, combining
    ones none, a control character -1."""
    w = 0
    for ch in s:
        if unicodedata.category(ch) == "Cc":
            return -1
        if unicodedata.combining(ch):
            continue
        w += 2 if unicodedata.east_asian_width(ch) in "WF" else 1
    return w


@settings(max_examples=100, deadline=None)
@given(data=st.data(), n=st.integers(1, 4))
def test_with_wcwidth_installed_the_widths_are_tabulate_s(data, n):
    """Where wcwidth is installed tabulate measures display width with it (a wide character
    two columns); pipetable then does too (a cell wcswidth cannot measure goes to tabulate)."""
    import tabulate as tab

    cell = st.text(alphabet="ab1 宽字κ\u0307–\t", max_size=8)
    headers = data.draw(st.lists(cell, min_size=n, max_size=n))
    rows = data.draw(st.lists(st.lists(cell, min_size=n, max_size=n), min_size=1, max_size=4))
    t = Table("", headers, rows)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(tab, "wcwidth", types.SimpleNamespace(wcswidth=_wcswidth))
        mp.setattr(tab, "WIDE_CHARS_MODE", True)
        mp.setattr(pipetable, "WIDTH", _wcswidth)
        assert _tabulate(Table("", ["宽"], [["a"]])) == "| 宽   |\n|------|\n| a    |"
        assert md_table(t) == _tabulate(t)


def test_what_pipetable_does_not_write_is_left_to_tabulate():
    """None (tabulate writes it): no rows, no headers, a row longer than the headers or none
    as long, a line break, an ANSI escape, tabulate's separating-line marker."""
    ok = (["a", "b"], [["1", "2"]])
    assert pipetable.pipe_table(*ok) == "| a   | b   |\n|-----|-----|\n| 1   | 2   |"
    assert pipetable.pipe_table(["a", "b"], [["1", "2"], ["3"]]) is not None   # filled
    for headers, rows in [(["a", "b"], []), ([], [["1"]]), (["a"], [["1", "2"]]),
                          (["a", "b"], [["1"]]), (["a"], [["x\ny"]]), (["a\r"], [["1"]]),
                          (["a"], [["\x1b[31mred\x1b[0m"]]), (["a"], [["\x01"]])]:
        assert pipetable.pipe_table(headers, rows) is None, (headers, rows)
        t = Table("", headers, rows)
        assert md_table(t) == _tabulate(t)
