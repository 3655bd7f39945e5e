"""report/boxtable.py draws a laid-out table's lines without rich (issue 22: `check -v` spent
~1 s in rich's table rendering).  The judge is rich itself: on every table of the bundled
specs at several widths, and on random tables (hypothesis), the lines are the characters
rich's Table prints for the same table — and where they could not be (colour, a character
that is not one cell wide, a tab, a table wider than the width), boxtable gives way to rich."""
from __future__ import annotations

import io

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import ROOT, SPEC

from cvtsize.report import boxtable
from cvtsize.report.layout import fit, rich_table
from cvtsize.report.tables import Table


def _rich(table, width):
    """What rich prints for ``table`` at ``width`` on a stream without colour."""
    from rich.console import Console

    buf = io.StringIO()
    Console(file=buf, width=width, color_system=None, highlight=False,
            legacy_windows=False).print(table, width=width)
    return buf.getvalue().split("\n")[:-1]


@pytest.fixture(scope="module")
def tables():
    """Every table `check -v` prints for the bundled specs (the reference one without its
    drive cycle, the series CVT)."""
    from cvtsize.pipeline import run
    from cvtsize.report.tables import stage_tables
    from cvtsize.spec import load_spec

    out = []
    for spec in (SPEC, ROOT / "specs" / "scvt-truck.yaml"):
        for stage in run(load_spec(spec)).stages:
            out += stage_tables(stage)
    return out


@pytest.mark.parametrize("width", [40, 60, 80, 100, 140, 220])
def test_every_bundled_table_is_drawn_as_rich_draws_it(tables, width):
    drawn = 0
    for t in tables:
        for block in fit(t, width):
            if block.table is None:
                continue
            sub, widths = block.table
            mine = boxtable.lines(sub.headers, sub.rows, widths, width)
            if mine is None:      # only where rich must shrink it: wider than the width
                assert sum(w + 3 for w in widths) + 1 > width, (t.title, width)
                continue
            assert mine == _rich(rich_table(sub, widths), width), (t.title, width)
            drawn += 1
    assert drawn >= len(tables) // 2


_WORDS = st.text(alphabet="abcXYZ019.,-–[]/%·κΨ\u0307 ", min_size=0, max_size=30)


@settings(max_examples=150, deadline=None)
@given(data=st.data(), n=st.integers(1, 5), rows=st.integers(1, 6))
def test_a_random_table_is_drawn_as_rich_draws_it(data, n, rows):
    """Cells of words, spaces (several, leading, trailing), newlines and words longer than
    their column (rich folds them); fixed column widths that fit the width."""
    cell = st.one_of(_WORDS, st.builds(lambda a, b: f"{a}\n{b}", _WORDS, _WORDS))
    headers = data.draw(st.lists(_WORDS, min_size=n, max_size=n))
    body = data.draw(st.lists(st.lists(cell, min_size=n, max_size=n), min_size=rows,
                              max_size=rows))
    widths = data.draw(st.lists(st.integers(1, 14), min_size=n, max_size=n))
    width = sum(w + 3 for w in widths) + 1 + data.draw(st.integers(0, 20))
    mine = boxtable.lines(headers, body, widths, width)
    assert mine is not None
    assert mine == _rich(rich_table(Table("", headers, body), widths), width)


def test_what_boxtable_does_not_draw_is_left_to_rich():
    """None (rich draws it): a table wider than the width, a character two cells wide, a
    tab, no rows, more cells than headers."""
    ok = (["a", "b"], [["1", "2"]], [3, 3])
    assert boxtable.lines(*ok, 40) is not None
    assert boxtable.lines(*ok, 12) is None                    # 3 + 3 + 3·2 + 1 = 13 > 12
    assert boxtable.lines(["a", "b"], [["宽", "2"]], [3, 3], 40) is None
    assert boxtable.lines(["a", "b"], [["1\t", "2"]], [3, 3], 40) is None
    assert boxtable.lines(["a", "b"], [], [3, 3], 40) is None
    assert boxtable.lines(["a", "b"], [["1", "2", "3"]], [3, 3], 40) is None


def test_check_v_with_colour_is_still_rich_s():
    """`--color always`: the tables keep rich's styles (the bold header): drawn by rich."""
    from conftest import CliRunner

    from cvtsize.cli import app

    r = CliRunner().invoke(app, ["check", str(SPEC), "-v", "--color", "always"],
                           env={"COLUMNS": "120"})
    assert r.exit_code == 0
    head = next(ln for ln in r.stdout.splitlines() if "┃" in ln)
    assert "\x1b[1m" in head                                   # rich's bold header
