"""Hostile and absurd specs (issue 15): hypothesis strategies that mutate the bundled specs,
and the property every mutant must keep.

The mutation classes (``CLASSES``): deleted and unknown keys, type changes, special numbers,
unit strings, swapped values, YAML syntax damage, anchors and aliases (bombs, recursion),
Python tags, encodings, deep or huge files, duplicate keys, physically extreme values,
control edge cases, perturbed values (several scaled within a factor of three: unusual but
mostly valid designs that reach every stage); odd paths are tests/test_hostile.py's. Each
draws a base spec (the reference without its
simulation, the thesis-gains spec, the truck SCVT, the two starters, the reference with a
20 s simulation) and one mutation of its class.

The property (``check_case``): ``cvtsize check`` exits 0, 1 or 2 — never 3 —, prints no
traceback and no Python or numpy warning, gives the same exit code in every output format
(each renders without an exception), and a failed ``report -o`` leaves nothing behind. Its
wall time is measured, never asserted: the long profile reports the cases over ``LIMIT``
seconds (at the reference spec's size; 3 × for the base with a 20 s drive cycle).

Used by tests/test_fuzz.py (a fast profile in the normal run) and tests/fuzz_long.py (the
long profile: ``python tests/fuzz_long.py --cases 5000``, or ``pytest -m fuzz_long``).

``REGRESSIONS`` and ``ARG_REGRESSIONS`` keep each exit-3 and absurd-value case of issue 24 as
a fixed case (``check_regression``, ``check_arg_regression``): tiny numbers in spec fields, the
values that break no law (plausibility warnings) and those no system has (spec errors), a
catch-all waiver, stdout in cp1252 and ascii, a path name too long, an empty SPEC, a folder
without a spec (exit 5), and the identification files that were IndexError / KeyError.
"""
from __future__ import annotations

import gc
import io
import random
import re
import time
from pathlib import Path

import yaml
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[1]
LIMIT = 2.0          # seconds per case, at the reference spec's size: reported, not asserted


def _text(path: Path) -> str:
    return path.read_text(encoding="utf-8")


def _bases() -> dict:
    ref = _text(ROOT / "specs" / "cs-pto.yaml")
    cut = ref.index("\nsimulation:")
    no_sim = ref[:cut] + "\n"
    short_sim = ref[:cut] + ("\nsimulation:\n  cycle: whtc\n  whtc: {low_speed: 1000 rpm, "
                             "preferred_speed: 1300 rpm, high_speed: 2200 rpm}\n"
                             "  start: 600 s\n  duration: 20 s\n")
    starters = {n: _text(ROOT / "cvtsize" / "starters" / f"{n}.yaml")
                .replace("{schema}", "cvtsize.schema.json").replace("{name}", "fuzz")
                for n in ("pto", "scvt")}
    return {"cs-pto": no_sim, "cs-pto-sim": short_sim,
            "thesis-gains": _text(ROOT / "specs" / "cs-pto-thesis-gains.yaml"),
            "scvt-truck": _text(ROOT / "specs" / "scvt-truck.yaml"),
            "starter-pto": starters["pto"], "starter-scvt": starters["scvt"]}


BASES = _bases()


# --- helpers on the parsed document -------------------------------------------------------
def walk(data, prefix=()):
    """Every (path, value) of the document, depth first (the root left out)."""
    out = []
    if isinstance(data, dict):
        for k, v in data.items():
            out.append((prefix + (k,), v))
            out += walk(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out.append((prefix + (i,), v))
            out += walk(v, prefix + (i,))
    return out


def at(data, path):
    for p in path:
        data = data[p]
    return data


def _set(data, path, value):
    parent = at(data, path[:-1])
    parent[path[-1]] = value


def _delete(data, path):
    parent = at(data, path[:-1])
    del parent[path[-1]]


def _dump(data) -> str:
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


def _leaves(data):
    return [(p, v) for p, v in walk(data) if not isinstance(v, (dict, list))]


def _numbers(data):
    """Leaves that are numbers, or quantity strings ('3000 rpm')."""
    return [(p, v) for p, v in _leaves(data)
            if (isinstance(v, (int, float)) and not isinstance(v, bool))
            or (isinstance(v, str) and re.match(r"^\s*[-+]?\d", v))]


def _number_of(v):
    if isinstance(v, (int, float)):
        return float(v), ""
    m = re.match(r"^\s*([-+]?[\d.]+(?:[eE][-+]?\d+)?)\s*(.*)$", v)
    return (float(m.group(1)), m.group(2)) if m else (1.0, "")


# --- the mutation classes ----------------------------------------------------------------
SPECIAL = [".nan", ".inf", "-.inf", "0", "-0.0", "-1", "1e308", "1e-308", "1" + "0" * 400,
           "-1e308", "true", "null", "''", "[]", "{}", "'nan'", "'inf rpm'", "1e-12", "9e99"]
UNITS = ["rpm", "rpm)", "(", "rpm[", "m/0", "rpm dB", "% %", "N/mm deg", "Nm", "KW", "kw",
         "Mpa", "e", "1/", "^2", "m^99", "°C", "furlong", "((N))", "N**2", "N·m", "mm/s/s",
         "bar bar", "1e5", "\u202e", "\x00", "rad", "s", "Hz", "dB", "-", ""]
JUNK_VALUES = [[], {}, [1, 2], {"a": 1}, "text", True, None, "", "x" * 5000, [[[]]], -1, 0]


def m_delete(rng, data):
    paths = [p for p, _ in walk(data)]
    _delete(data, rng.choice(paths))
    return _dump(data)


def m_unknown(rng, data):
    paths = [p for p, v in walk(data) if isinstance(v, dict)] + [()]
    target = at(data, rng.choice(paths))
    target[rng.choice(["idel", "speed ", "Name", "x" * 200, "_", "rate d_power", "1"])] = \
        rng.choice([1, "2 rpm", [3], {"a": 1}])
    return _dump(data)


def m_type(rng, data):
    p, _ = rng.choice(walk(data))
    _set(data, p, rng.choice(JUNK_VALUES))
    return _dump(data)


def m_special(rng, data):
    p, _ = rng.choice(_numbers(data))
    _set(data, p, "__MARK__")
    return _dump(data).replace("__MARK__", rng.choice(SPECIAL), 1)


def m_unit(rng, data):
    p, v = rng.choice(_numbers(data))
    x, _ = _number_of(v)
    _set(data, p, f"{x:g} {rng.choice(UNITS)}")
    return _dump(data)


def m_swap(rng, data):
    leaves = _leaves(data)
    (p1, v1), (p2, v2) = rng.sample(leaves, 2)
    _set(data, p1, v2)
    _set(data, p2, v1)
    return _dump(data)


def m_syntax(rng, text):
    ops = [lambda t: t[:rng.randrange(len(t))],
           lambda t: t.replace(":", "", 1 + rng.randrange(3)),
           lambda t: t.replace("  ", "\t", 1),
           lambda t: "\n".join(ln if rng.random() > 0.05 else ln + " ]" for ln in t.splitlines()),
           lambda t: t + "\n---\nsecond: document\n",
           lambda t: "{" + t,
           lambda t: t.replace("\n", "\n" + " " * rng.randrange(1, 5), 1)]
    return rng.choice(ops)(text)


def m_alias(rng, text):
    n = rng.randrange(2, 10)
    k = rng.randrange(2, 10)
    bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * n)}]\n" for i in range(1, k))
    ops = [lambda t: t + "\n" + bomb,
           lambda t: t + "\nloop: &r [*r]\n",
           lambda t: t.replace("engine:", "engine: &e", 1) + "\nextra: *e\n",
           lambda t: t + "\nref: *undefined\n"]
    return rng.choice(ops)(text)


def m_tag(rng, text):
    tags = ["!!python/object/apply:os.system ['echo pwned']", "!!python/name:os.system",
            "!!binary aGVsbG8=", "!!set {a, b}", "!custom 3", "!!timestamp 2001-12-14",
            "!!omap [a: 1]"]
    lines = text.splitlines()
    i = rng.randrange(len(lines))
    if ":" in lines[i] and not lines[i].lstrip().startswith("#"):
        key = lines[i].split(":", 1)[0]
        lines[i] = f"{key}: {rng.choice(tags)}"
    return "\n".join(lines) + "\n"


def m_encoding(rng, text):
    ops = [lambda t: ("\ufeff" + t).encode("utf-8"), lambda t: t.encode("utf-16"),
           lambda t: t.replace("Ψ", "\xe9").encode("latin-1", "replace"),
           lambda t: t.encode("utf-8")[:-1] + b"\xff\xfe",
           lambda t: t.encode("utf-8").replace(b"\n", b"\r\n"),
           lambda t: t.encode("utf-8") + b"\x00"]
    return rng.choice(ops)(text)


def m_huge(rng, text):
    ops = [lambda t: t + "\ndeep: " + "[" * (n := rng.randrange(30, 1200)) + "]" * n + "\n",
           lambda t: t + "\ndeep: " + "{a: " * 60 + "1" + "}" * 60 + "\n",
           lambda t: t + "\nlong: '" + "x" * rng.randrange(10_000, 2_000_000) + "'\n",
           lambda t: t + "".join(f"\nk{i}: {i}" for i in range(rng.randrange(100, 5000)))]
    return rng.choice(ops)(text)


def m_duplicate(rng, text):
    lines = text.splitlines()
    idx = [i for i, ln in enumerate(lines) if re.match(r"^\s*\w+:", ln)]
    i = rng.choice(idx)
    lines.insert(i + 1, lines[i])
    return "\n".join(lines) + "\n"


def m_extreme(rng, data):
    p, v = rng.choice(_numbers(data))
    x, unit = _number_of(v)
    f = 10 ** rng.choice([-12, -6, -3, -1, 1, 3, 6, 12, 300]) * rng.choice([1, -1])
    _set(data, p, f"{x * f:g} {unit}".strip() if unit else x * f)
    return _dump(data)


def m_perturb(rng, data):
    """Several values scaled within a factor of three: mostly valid, unusual designs that
    reach every stage."""
    nums = _numbers(data)
    for p, v in rng.sample(nums, min(len(nums), rng.randrange(1, 6))):
        x, unit = _number_of(v)
        y = x * rng.uniform(0.3, 3.0)
        _set(data, p, f"{y:.6g} {unit}".strip() if unit else y)
    return _dump(data)


def m_control(rng, data):
    ops = []
    if isinstance(data.get("control"), dict):
        ctl = data["control"]
        ops += [lambda: ctl.setdefault("grid", {}).update({"engine_speed": []}),
                lambda: ctl.setdefault("grid", {}).update({"engine_speed": ["800 rpm"]}),
                lambda: ctl.setdefault("grid", {}).update({"engine_acceleration": ["0 rpm/s"]}),
                lambda: ctl.setdefault("grid", {}).update(
                    {"engine_speed": [f"{600 + 10 * i} rpm" for i in range(60)]}),
                lambda: ctl.update({"valve": []}),
                lambda: ctl["valve"][0].update({"delay": rng.choice(["0 ms", "2 s", "1e308 s"])}),
                lambda: ctl["valve"][0].update({"poles": [], "gain": "1 N"}),
                lambda: ctl.setdefault("bounds", {}).update(
                    {"speed_sensitivity": {"max": "-26 dB", "below": rng.choice(
                        ["1e9 Hz", "1e5 Hz", "1e-9 Hz", "0 Hz"])}}),
                lambda: ctl.setdefault("inner", {}).update({"structure": "PI",
                                                            "integral_times": ["1e-9 s"]}),
                lambda: ctl.update({"frequency_points": rng.choice([1, 19, 2001, 100000])}),
                lambda: ctl.update({"gains": {"inner": "1e-12 1/N", "outer": "1e9 N/(rad/s)"}})]
    ops += [lambda: data.update({"load_cases": []}),
            lambda: data.update({"load_cases": data.get("load_cases", [])[:1] * 60}),
            lambda: data.update({"waive": [{"check": "*", "reason": "all"}]}),
            lambda: data.update({"waive": [{"check": "x", "reason": "r", "expires": "yesterday"}]})]
    rng.choice(ops)()
    return _dump(data)


CLASSES = {
    "deleted key": ("data", m_delete), "unknown key": ("data", m_unknown),
    "type change": ("data", m_type), "special number": ("data", m_special),
    "unit string": ("data", m_unit), "swapped values": ("data", m_swap),
    "yaml syntax": ("text", m_syntax), "anchors and aliases": ("text", m_alias),
    "python tag": ("text", m_tag), "encoding": ("text", m_encoding),
    "deep or huge": ("text", m_huge), "duplicate key": ("text", m_duplicate),
    "extreme value": ("data", m_extreme), "control edge case": ("data", m_control),
    "perturbed values": ("data", m_perturb),
}


def mutate(base: str, cls: str, seed: int) -> bytes:
    """The bytes of one mutant of ``base`` (a BASES key) by mutation class ``cls``."""
    rng = random.Random(seed)
    kind, fn = CLASSES[cls]
    text = BASES[base]
    out = fn(rng, yaml.safe_load(text)) if kind == "data" else fn(rng, text)
    return out if isinstance(out, bytes) else out.encode("utf-8")


_WARM = []


def _warm(runner, tmp):
    """Run the base with the drive cycle once, untimed, per process: the first simulation
    compiles the numba kernel (~25 s on a fresh installation, then cached) — a cost of the
    installation, not of a case."""
    if _WARM:
        return
    from cvtsize.cli import app

    spec = tmp / "warm.yaml"
    spec.write_text(BASES["cs-pto-sim"])
    runner.invoke(app, ["check", str(spec), "-q"])
    spec.unlink()
    _WARM.append(True)


@st.composite
def mutants(draw):
    return (draw(st.sampled_from(sorted(BASES))), draw(st.sampled_from(sorted(CLASSES))),
            draw(st.integers(0, 2 ** 31)))


# --- the property ------------------------------------------------------------------------
WARNING_LINE = re.compile(r"(Warning|warning):|RuntimeWarning|DeprecationWarning|Traceback")


def _timed(runner, spec, timed: bool = True):
    """`cvtsize check SPEC -f json` in this process: (result, seconds).  ``timed``: the test
    session's heap is collected and frozen first, so that the seconds are the tool's, not the
    collector's walking that heap (a collection of it costs ~0.3 s: only where the seconds are
    read, the long profile)."""
    import contextlib

    from shared_runs import fresh

    from cvtsize.cli import app

    if timed:
        gc.collect()
        gc.freeze()
    try:     # a timed case is a run of its own, never a copy of an earlier one
        with fresh() if timed else contextlib.nullcontext():
            t0 = time.perf_counter()
            r = runner.invoke(app, ["check", str(spec), "-f", "json"])
            return r, time.perf_counter() - t0
    finally:
        if timed:
            gc.unfreeze()


def _caught(runner, spec, timed: bool):
    """``_timed``, and the outcome the check rendered, caught on its way out of
    ``cvtsize.cli.runs.outcome`` (a spy: the formats below render that run, not a second
    one): (result, seconds, [outcome]) — no outcome when the check ran none (a cache hit)."""
    from cvtsize.cli import runs

    real, seen = runs.outcome, []

    def spy(*args, **kwargs):
        seen.append(real(*args, **kwargs))
        return seen[-1]

    runs.outcome = spy
    try:
        return (*_timed(runner, spec, timed), seen)
    finally:
        runs.outcome = real


def limit_of(base: str) -> float:
    """The time a case of ``base`` should take at most (the long profile's report)."""
    return LIMIT * (3 if base == "cs-pto-sim" else 1)   # + the 20 s drive cycle


def check_case(runner, tmp: Path, base: str, cls: str, seed: int, report: bool = False,
               timed: bool = False):
    """Run one mutant through `cvtsize check` (and `report -o`); return (exit code, seconds).
    Raises AssertionError when the property does not hold. ``timed``: the numba kernel is
    compiled first (untimed) so that the seconds are the case's, and a case over its limit is
    timed once more (the better of the two: a busy machine's pause is not the case's)."""
    import json

    from cvtsize.cli import app
    from cvtsize.cli.runs import outcome
    from cvtsize.report import formats
    from cvtsize.report.document import Document

    if timed:
        _warm(runner, tmp)
    spec = tmp / "spec.yaml"
    spec.write_bytes(mutate(base, cls, seed))
    r, dt, seen = _caught(runner, spec, timed)
    where = f"{base} / {cls} / seed {seed}"
    assert r.exit_code in (0, 1, 2), f"{where}: exit {r.exit_code}: {r.output[-800:]}"
    assert not WARNING_LINE.search(r.stderr), f"{where}: stderr: {r.stderr[-800:]}"
    assert r.exception is None or isinstance(r.exception, SystemExit), f"{where}: {r.exception!r}"
    doc = json.loads(r.stdout)
    assert doc["exit_code"] == r.exit_code, where
    if timed and dt > limit_of(base):
        dt = min(dt, _timed(runner, spec)[1])
    o = seen[0] if len(seen) == 1 else outcome(spec, False)    # the run the check printed
    assert o.code == r.exit_code, where
    doc = Document("check", "outcomes", [o], o.code, tuple(o.errors))
    for name in formats.names("outcomes"):       # every format renders: the same code
        formats.write(doc, name, formats.Options(), io.StringIO())
    if report:
        out = tmp / "rep" / "report.md"
        rr = runner.invoke(app, ["report", str(spec), "-o", str(out), "--no-plots"])
        assert rr.exit_code == r.exit_code, f"{where}: report exit {rr.exit_code}"
        if rr.exit_code == 2:
            assert not (tmp / "rep").exists() or not any((tmp / "rep").iterdir()), where
    return r.exit_code, dt


# --- regressions: every exit-3 and absurd-value case of issue 24 (items 1-3) -------------------
#: (name, base, text replaced, replacement, exit codes allowed, a check id it must carry or the
#: dotted path its spec error must name); each was exit 3, or exit 0 without a word, before
REGRESSIONS = [
    ("1e-308 in a spec field: the valve delay (ZeroDivisionError)", "cs-pto-sim",
     "      delay: 2 ms", "      delay: 1e-308 ms", (2,), "control.valve[0].delay"),
    ("1e-308 in a spec field: c_s", "cs-pto", "  c_s: 0.3 ", "  c_s: 1e-308 ", (0, 1, 2), None),
    ("1e-308 in a spec field: the pressure limit", "cs-pto", "  max_pressure: 60 bar ",
     "  max_pressure: 1e-308 bar ", (1, 2), None),
    ("1e-308 in a spec field: the centre distance", "cs-pto", "  centre_distance: 140 mm ",
     "  centre_distance: 1e-308 mm ", (2,), None),
    ("half_sheave_angle 0.001 deg: possible, unusual", "cs-pto", "  half_sheave_angle: 11 deg ",
     "  half_sheave_angle: 0.001 deg ", (0, 1), "plausibility.variator.half_sheave_angle"),
    ("load.efficiency 1e-9: possible, unusual", "cs-pto", "  efficiency: 0.87 ",
     "  efficiency: 1e-9 ", (0, 1), "plausibility.load.efficiency"),
    ("driveline.max_power 1e-9 kW: no engine", "scvt-truck", "  max_power: 136 kW",
     "  max_power: 1e-9 kW", (2,), "driveline.max_power"),
    ("kappa_fit.c_k 1e308: κ ≤ 0 on the range", "cs-pto", "  kappa_model: fit",
     "  kappa_model: fit\n  kappa_fit: {c_k: 1e308}", (2,), "clamping.kappa_fit.c_k"),
    ("a waiver of everything (item 11)", "cs-pto", "layout: pto",
     "layout: pto\nwaive: [{check: '*', reason: all}]", (2,), "waive[0].check"),
]


def check_regression(runner, tmp: Path, name: str):
    """One REGRESSIONS case through `check -f json` (and every format): its exit code, no
    traceback or warning on stderr, and the finding it must carry."""
    import json

    from cvtsize.cli import app
    from cvtsize.cli.runs import outcome
    from cvtsize.report import formats
    from cvtsize.report.document import Document

    _, base, old, new, codes, expect = next(r for r in REGRESSIONS if r[0] == name)
    text = BASES[base]
    assert old in text, (name, old)
    spec = tmp / "spec.yaml"
    spec.write_text(text.replace(old, new, 1), encoding="utf-8")
    r = runner.invoke(app, ["check", str(spec), "-f", "json"])
    assert r.exit_code in codes, f"{name}: exit {r.exit_code}: {r.output[-600:]}"
    assert not WARNING_LINE.search(r.stderr), f"{name}: {r.stderr[-600:]}"
    doc = json.loads(r.stdout)
    if expect is not None:
        found = {c["id"] for c in doc.get("checks", [])} | {e["path"] for e in doc["errors"]}
        assert expect in found, (name, sorted(found)[:20])
    o = outcome(spec, False)
    for fmt in formats.names("outcomes"):
        formats.write(Document("check", "outcomes", [o], o.code, tuple(o.errors)), fmt,
                      formats.Options(), io.StringIO())
    return r.exit_code


#: the command-line and identification cases (items 2, 3): a name; the arguments and the exit
#: code are ``_arg_case``'s (files made in ``tmp``)
ARG_REGRESSIONS = ("JUnit on a cp1252 stdout", "the text on an ascii stdout",
                   "a path name too long", "an empty SPEC", "a folder without a spec",
                   "an identification line beyond Nyquist", "a segment without periods",
                   "an output that is its own input", "a data header naming a column twice")


def _ident_files(tmp: Path):
    """A small multisine experiment: (data CSV, its description as a dict)."""
    import json

    import numpy as np

    from cvtsize.ident import multisine as ms

    x = ms.design(ms.Design(1000, 10, (10, 200), kind="odd-random", inputs=("u",), periods=2,
                            realizations=2, offset=0, amplitude=1, limits=(-1, 1), seed=1))
    n = x.design.samples_per_period
    u = x.signals[:, 0]
    f = np.fft.rfftfreq(n, 1e-3)
    y = np.fft.irfft(np.fft.rfft(u.reshape(-1, n), axis=1) / (1 + 1j * f / 30), n=n).ravel()
    data = tmp / "d.csv"
    np.savetxt(data, np.column_stack([np.arange(u.size) / 1000, u, y]), fmt="%.12g",
               delimiter=",", header="time_s,u,y", comments="")
    return data, json.loads(json.dumps(x.description()))


def _arg_case(tmp: Path, name: str):
    """The command line of one ARG_REGRESSIONS case and the exit code it must give."""
    import json

    if name == "JUnit on a cp1252 stdout":
        (tmp / "s.yaml").write_text(BASES["cs-pto"], encoding="utf-8")
        return ["check", str(tmp / "s.yaml"), "-f", "junit"], 0
    if name == "the text on an ascii stdout":
        (tmp / "s.yaml").write_text(BASES["scvt-truck"], encoding="utf-8")
        return ["check", str(tmp / "s.yaml"), "-v"], 0
    if name == "a path name too long":
        return ["check", str(tmp / ("a" * 300 + ".yaml"))], 2
    if name == "an empty SPEC":
        return ["check", ""], 2
    if name == "a folder without a spec":
        (tmp / "empty").mkdir(exist_ok=True)
        return ["check", str(tmp / "empty")], 5
    data, desc = _ident_files(tmp)
    ident = ["identify", str(data), "--input", "u", "--output", "y"]
    if name == "an output that is its own input":
        return ["identify", str(data), "--input", "u", "--output", "u", "--period", "1"], 2
    if name == "a data header naming a column twice":
        rows = data.read_text().splitlines()
        dup = tmp / "dup.csv"
        dup.write_text("time_s,u,y,u\n" + "\n".join(r + "," + r.split(",")[1] for r in rows[1:])
                       + "\n")
        (tmp / "desc.json").write_text(json.dumps(desc))
        return ["identify", str(dup), "--excitation", str(tmp / "desc.json"), "--input", "u",
                "--output", "y"], 2
    if name == "an identification line beyond Nyquist":
        desc["lines"][-1] = desc["samples_per_period"] // 2 + 7           # IndexError before
    else:
        desc["segments"][1].pop("periods")                                 # KeyError before
    (tmp / "bad.json").write_text(json.dumps(desc, indent=1))
    return ident + ["--excitation", str(tmp / "bad.json")], 2


def check_arg_regression(runner, tmp: Path, name: str):
    """One ARG_REGRESSIONS case: its exit code, never a traceback; a refusal says why on
    stderr; output to a stream of another encoding is in that encoding (item 1)."""
    from conftest import CliRunner

    from cvtsize.cli import app

    args, code = _arg_case(tmp, name)
    charset = next((c for c in ("cp1252", "ascii") if f" {c} " in name), None)
    r = (CliRunner(charset=charset) if charset else runner).invoke(app, args)
    assert r.exit_code == code, f"{name}: exit {r.exit_code}: {r.output[-600:]}"
    assert "Traceback" not in r.output and "internal error" not in r.output, r.output
    assert not WARNING_LINE.search(r.stderr), r.stderr
    if charset:
        r.stdout_bytes.decode(charset)               # what it says it is
    else:
        assert r.stderr.strip(), name                # it says why
    return r.exit_code
