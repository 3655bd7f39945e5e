"""Presenter of a design study's sweep (results.SweepResult): its tables and figures.

Tables: the study, the failure probability of every check that failed in some design (and
the overall verdict) with its Wilson interval, the sensitivities of those checks, the
designs (as many as --max-rows keeps) and the Pareto front.  Figures: the pass/fail map over
two inputs coloured by the deciding check with margin contours, the failure probabilities
with their intervals, a tornado of the sensitivities and the Pareto front.
"""
from __future__ import annotations

import math

import numpy as np

from ...results import SweepResult
from ...units import pretty
from . import register
from ..plots import Plot
from ..tables import Table

#: rows of the probability and sensitivity tables (the most likely failures first)
MOST_CHECKS = 25
#: checks in the failure-probability figure
FIGURE_CHECKS = 15


def _num(x, spec=".4g") -> str:
    return "–" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def _pct(p) -> str:
    return "–" if p is None else f"{100 * p:.3g} %"


def _summary(s) -> Table:
    st, c = s["study"], s["counts"]
    inputs = "; ".join(f"{v['name']} ({v['how']}{', n ' + str(v['n']) if v.get('n') else ''})"
                       for v in st["inputs"])
    rows = [["study", f"{st['path']} (hash {st['hash']})"], ["base spec", st["spec"]],
            ["method", f"{st['method']}" + (f", {st['samples']} samples" if st["samples"] else "")
             + f", seed {st['seed']}"],
            ["stages", f"{st['stages']} ({st['engine']} engine)"], ["inputs", inputs],
            ["designs", str(c["designs"]) + (f" ({c['resumed']} resumed)" if c["resumed"] else "")],
            ["passed / failed", f"{c['passed']} / {c['failed']}"],
            ["invalid specs / errors", f"{c['invalid']} / {c['errors']}"]]
    if s.get("output"):
        rows.append(["rows written to", s["output"]])
    return Table("Study", ["", "value"], rows)


def _failing(s) -> list:
    by = s["failure_probability"]["by_check"]
    ids = [k for k, v in by.items() if v["failed"]]
    return sorted(ids, key=lambda k: (by[k]["severity"] != "error", -(by[k]["p"] or 0), k))


def _probabilities(s) -> Table:
    fp = s["failure_probability"]
    rows = []
    for name, rec, sev in [("overall (the verdict)", fp["overall"], "error"),
                           ("invalid spec", fp["invalid"], "–")] \
            + [(k, fp["by_check"][k], fp["by_check"][k]["severity"]) for k in _failing(s)]:
        lo, hi = rec["ci95"]
        rows.append([name, sev, _pct(rec["p"]), f"{_pct(lo)} … {_pct(hi)}", str(rec["failed"]),
                     str(rec["n"])])
    never = len(fp["by_check"]) - len(_failing(s))
    shown, rest = rows[:MOST_CHECKS + 2], len(rows) - MOST_CHECKS - 2
    note = (f"{never} checks never failed. p = failed / n; the interval is Wilson's at 95 %. "
            "A check's n counts the designs that ran and have it; `overall` fails on an error "
            "check no waiver accepts.") + (f" … {rest} more checks in the JSON." if rest > 0 else "")
    return Table("Failure probability", ["check", "severity", "p", "95 % interval", "failed", "n"],
                 shown, note=note, highlight=[False, False] + [True] * (len(shown) - 2))


def _sensitivity(s) -> Table:
    sens = s["sensitivity"]
    rows = []
    for cid in [k for k in _failing(s) if k in sens["by_check"]][:MOST_CHECKS]:
        for r in sens["by_check"][cid][:3]:
            if sens["method"] == "sobol":
                rows.append([cid, r["input"], f"{r['S1']:.3f} ± {r['S1_conf']:.3f}",
                             f"{r['ST']:.3f} ± {r['ST_conf']:.3f}"])
            else:
                rows.append([cid, r["input"], f"{r['rho']:+.3f}"])
    head = (["check", "input", "S1", "ST"] if sens["method"] == "sobol"
            else ["check", "input", "ρ (Spearman)"])
    return Table("Sensitivity of the checks that fail (the three strongest inputs)", head, rows,
                 note=sens["note"] + "; of the margin: positive when the check passes.")


def _designs(s) -> Table:
    names = [v["name"] for v in s["study"]["inputs"]]
    units = [v["unit"] for v in s["study"]["inputs"]]
    rows = []
    for d in s["designs"]:
        verdict = {"ok": "pass" if d["passed"] else "FAIL"}.get(d["status"], d["status"])
        why = ", ".join(d["failed_checks"]) if d["status"] == "ok" else \
            f"{d.get('path') or ''}: {d.get('message')}"
        rows.append([str(d["design"])] + [_num(d["inputs"][n]) for n in names] + [verdict, why])
    c = s["counts"]
    note = "" if c["shown"] == c["designs"] else f"{c['shown']} of {c['designs']} designs shown."
    return Table("Designs", ["design"] + [n if u == "-" else f"{n} [{pretty(u)}]"
                                          for n, u in zip(names, units)] + ["verdict", "why"],
                 rows, note=note, highlight=[r[-2] != "pass" for r in rows])


def _pareto(s) -> Table:
    p = s["pareto"]
    (a, b) = p["axes"]
    head = [f"{ax['sense']} {ax['result']}" + ("" if ax["unit"] == "-" else f" [{pretty(ax['unit'])}]")
            for ax in (a, b)]
    rows = [[str(d), _num(x), _num(y)] for d, (x, y) in zip(p["designs"], p["points"])]
    return Table("Pareto front of the passing designs", ["design"] + head, rows, note=p["note"])


def tables(res) -> list[Table]:
    s = res.summary
    sens = _sensitivity(s)
    out = [_summary(s), _probabilities(s)] + ([sens] if sens.rows else []) + [_designs(s)]
    return out + ([_pareto(s)] if "pareto" in s else [])


def plots(res) -> list[Plot]:
    from . import sweep_figures as f

    out = []
    if len(res.columns["inputs"]) >= 1:
        out.append(Plot("Pass/fail map", "study_map", lambda fig: f.draw_map(fig, res)))
    if res.summary["failure_probability"]["overall"]["n"]:
        out.append(Plot("Failure probability per check", "study_probability",
                        lambda fig: f.draw_probability(fig, res)))
    if any(res.summary["sensitivity"]["by_check"].values()):
        out.append(Plot("Sensitivities", "study_tornado", lambda fig: f.draw_tornado(fig, res)))
    if "pareto" in res.summary:
        out.append(Plot("Pareto front", "study_pareto", lambda fig: f.draw_pareto(fig, res)))
    return out


register(SweepResult, tables=tables, plots=plots)
