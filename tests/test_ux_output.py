"""Output in any terminal (issue 24, items 1, 4, 5): every test runs the real command line and
reads what it printed — the encodings of Windows agents and bare containers, the widths of a
narrow and a wide terminal — never the renderer's code."""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest
from rich.cells import cell_len

from conftest import ROOT, SPEC


def _cli(*args, env=None, cwd=None, text=True):
    e = dict(os.environ, CVTSIZE_NO_CACHE="1", **(env or {}))
    e.pop("FORCE_COLOR", None)
    e.pop("GITHUB_ACTIONS", None)
    return subprocess.run([sys.executable, "-m", "cvtsize", *args], capture_output=True,
                          text=text, env=e, cwd=cwd)


FORMATS = ("json", "junit", "text", "github", "markdown")


def _run(*args, charset="utf-8", env=None):
    """In this process, stdout in ``charset`` (click's runner: the stream a Windows agent or a
    bare container gives, without starting a process)."""
    from conftest import CliRunner

    from cvtsize.cli import app

    return CliRunner(charset=charset, env={"GITHUB_ACTIONS": None, **(env or {})}).invoke(
        app, list(args))


@pytest.fixture(scope="module")
def utf8():
    """Each format's output in UTF-8 (the reference the other encodings must match)."""
    out = {}
    for fmt in FORMATS:
        r = _run("check", str(SPEC), "-f", fmt)
        assert r.exit_code == 0, r.output
        out[fmt] = r.stdout_bytes.decode("utf-8")
    return out


def _junit_items(xml):
    """Every element with its text and attributes (the stage times vary from run to run)."""
    return [(e.tag, {k: v for k, v in e.attrib.items() if k != "time"}, e.text)
            for e in ET.fromstring(xml).iter()]


# --- 1. no crash on an encoding -------------------------------------------------------------
def test_1_the_issues_windows_agent_writes_junit():
    """PYTHONIOENCODING=cp1252 cvtsize check -f junit specs/cs-pto.yaml: exit 3 before."""
    r = _cli("check", "-f", "junit", str(SPEC), env={"PYTHONIOENCODING": "cp1252"}, text=False)
    assert r.returncode == 0, r.stderr
    assert r.stdout.isascii() and ET.fromstring(r.stdout).get("tests")


@pytest.mark.parametrize("encoding", ["cp1252", "ascii"])
def test_1_every_format_writes_in_any_encoding_and_the_documents_are_the_same(utf8, encoding):
    for fmt in FORMATS:
        r = _run("check", str(SPEC), "-f", fmt, charset=encoding)
        assert r.exit_code == 0, (fmt, r.output[-500:])
        out = r.stdout_bytes.decode(encoding)              # it is what it says it is
        if fmt in ("json", "junit"):
            assert out.isascii(), fmt                      # ASCII-safe: survives any re-encoding
        if fmt == "json":                                  # the same document, character for character
            assert json.loads(out) == json.loads(utf8["json"])
        elif fmt == "junit":
            assert _junit_items(out) == _junit_items(utf8["junit"])
        elif encoding == "ascii":
            assert out.isascii() and "?" not in out.replace("?)", ""), fmt
    r = _run("check", str(SPEC), charset=encoding)
    assert "kappa" in r.stdout or "κ" in r.stdout           # spelled, not dropped


@pytest.mark.parametrize("encoding", ["cp1252", "ascii"])
def test_1_spec_errors_and_the_schema_in_any_encoding(tmp_path, encoding):
    bad = tmp_path / "bad.yaml"
    bad.write_text(SPEC.read_text().replace("c_s: 0.3 ", "c_s: 0.3 κ ", 1), encoding="utf-8")
    r = _cli("check", str(bad), env={"PYTHONIOENCODING": encoding}, text=False)
    assert r.returncode == 2, r.stderr
    # click writes UTF-8 to a stream that says it is ASCII (an ASCII locale is taken as a
    # misconfigured one, as Python's own C-locale coercion does); cp1252 gets cp1252
    err = r.stderr.decode("utf-8" if encoding == "ascii" else encoding)
    assert "clamping.c_s" in err and "internal error" not in err
    r = _run("schema", charset=encoding)
    assert r.exit_code == 0 and r.stdout_bytes.isascii()
    assert json.loads(r.stdout_bytes) == json.loads(_run("schema").stdout)


# --- 5. -v fits the terminal, the verdict first ---------------------------------------------
def _too_wide(text: str, width: int) -> list[str]:
    """Lines wider than ``width`` on screen (rich's cell width: ω̇ is one cell), unless the
    line is one word that is longer by itself (a long path)."""
    return [ln for ln in text.splitlines() if cell_len(ln) > width
            and not (len(ln.split()) == 1 and len(ln.strip()) > width - 8)]


@pytest.mark.parametrize("width", [80, 200])
def test_5_verbose_fits_the_width_and_keeps_every_number_whole(width):
    r = _run("check", str(SPEC), "-v", env={"COLUMNS": str(width)})
    assert r.exit_code == 0
    lines = r.stdout.splitlines()
    assert lines[0].startswith("PASSED")                   # the verdict first in -v too
    assert _too_wide(r.stdout, width) == []
    doc = json.loads(_run("check", str(SPEC), "-f", "json").stdout)
    words = set(re.split(r"[\s│┃|]+", r.stdout))
    kin = doc["results"]["kinematics"]
    for b in kin["bands"]:                                 # numbers whole
        assert f"{b['primary_speed_rpm']:.0f}" in words and f"{b['ratio']:.3f}" in words
    flat = " ".join(r.stdout.split())
    for c in doc["checks"]:                                # every message whole, not in a
        assert " ".join(c["message"].split()) in flat, c["id"]   # 15-character column


@pytest.mark.parametrize("width", [80, 200])
def test_5_default_and_quiet_fit_and_the_many_spec_summary_has_totals(width):
    truck = ROOT / "specs" / "scvt-truck.yaml"
    r = _run("check", str(SPEC), str(truck), env={"COLUMNS": str(width)})
    assert r.exit_code == 0 and _too_wide(r.stdout, width) == []
    lines = r.stdout.splitlines()
    assert lines[0].startswith("PASSED") and "2 specs: 2 passed, 0 failed" in lines[0]
    total = " ".join(r.stdout[r.stdout.rindex("Total:"):].split())
    n = sum(len(json.loads(_run("check", str(p), "-f", "json").stdout)["checks"])
            for p in (SPEC, truck))
    assert total.startswith(f"Total: 2 specs: 2 passed, 0 failed; {n} checks:")
    assert total.endswith("exit code 0")


# --- 4. simulate's text: a verdict, and a checks table that is not cut ------------------------
@pytest.fixture(scope="module")
def short_sim(tmp_path_factory):
    """The reference spec with a 20 s stretch of the WHTC (the whole cycle costs seconds)."""
    text = (ROOT / "specs" / "cs-pto.yaml").read_text()
    cut = text.index("\nsimulation:")
    spec = tmp_path_factory.mktemp("sim") / "short.yaml"
    spec.write_text(text[:cut] + "\nsimulation:\n  cycle: whtc\n  whtc: {low_speed: 1000 rpm, "
                    "preferred_speed: 1300 rpm, high_speed: 2200 rpm}\n  start: 600 s\n"
                    "  duration: 20 s\n")
    return spec


def test_4_simulate_says_passed_or_failed_first_and_fits_80_columns(short_sim):
    r = _run("simulate", str(short_sim), env={"COLUMNS": "80"})
    doc = json.loads(_run("simulate", str(short_sim), "-f", "json").stdout)
    first = r.stdout.splitlines()[0]
    assert first.startswith("PASSED" if doc["exit_code"] == 0 else "FAILED")
    assert f"{len(doc['checks'])} checks" in " ".join(r.stdout.split()[:20])
    assert _too_wide(r.stdout, 80) == []
    assert not [ln for ln in r.stdout.splitlines() if re.fullmatch(r"[│ ]+", ln)]  # no blank rows
    flat = " ".join(r.stdout.split())
    for c in doc["checks"]:                                # every message readable, whole
        assert " ".join(c["message"].split()) in flat, c["id"]
    md = _run("simulate", str(short_sim), "-f", "markdown").stdout
    assert md.splitlines()[2].startswith(("**PASSED**", "**FAILED**"))
