"""The static pipeline's faster paths against their plain definitions (issue 22): the line map's
indexed path_at against a scan of every path, and the plausibility stage's cached usual ranges
against the field metadata read afresh."""
from __future__ import annotations

from cvtsize.fields import unit_of, usual_of
from cvtsize.spec import load_spec
from cvtsize.spec.loader import dotted
from cvtsize.stages import plausibility

from conftest import REFERENCE


def _scan(lines, line):
    on_line = [p for p, ln in lines.items() if ln == line]
    keys = [p for p in on_line if p and isinstance(p[-1], str)]
    return dotted(max(keys or on_line, key=len, default=()))


def test_path_at_is_the_scan_of_every_path_on_every_line():
    lm = load_spec(REFERENCE).lines
    n = max(lm.lines.values())
    for line in range(0, n + 3):            # before, on and after every line of the file
        assert lm.path_at(line) == _scan(lm.lines, line), line
    lm.lines[("added", 0)] = n + 1          # a map that grows after a look-up: indexed again
    assert lm.path_at(n + 1) == "added[0]" == _scan(lm.lines, n + 1)


def _plain_outside(spec, prefix=""):
    from cvtsize.section import Section

    out = []
    for name, info in type(spec).model_fields.items():
        value, path = getattr(spec, name), f"{prefix}.{name}" if prefix else name
        if isinstance(value, Section):
            out += _plain_outside(value, path)
        elif isinstance(value, list) and value and isinstance(value[0], Section):
            for i, item in enumerate(value):
                out += _plain_outside(item, f"{path}[{i}]")
        elif usual_of(info) is not None:
            u = usual_of(info)
            xs = plausibility._values(value)
            bad = [x for x in xs if (u.lo is not None and x < u.lo) or (u.hi is not None and x > u.hi)]
            out += [(path, bad[0], u, unit_of(info) or "-")] if bad else []
    return out


def test_the_cached_usual_ranges_flag_what_the_field_metadata_flags(variant):
    spec = variant("half_sheave_angle: 11 deg", "half_sheave_angle: 3 deg",
                   "c_s: 0.3 ", "c_s: 0.9 ")
    for path in (REFERENCE, spec):
        s = load_spec(path).spec
        for _ in range(2):                  # the first fills the cache, the second reads it
            assert plausibility.outside(s) == _plain_outside(s)
    assert plausibility.outside(load_spec(spec).spec)   # the variant is flagged somewhere
