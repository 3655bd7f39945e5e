"""`cvtsize size`: the design variables that minimize (or maximize) a result while every
error check passes — with the study's ``margin:`` per check family — found honestly:

* catalogue variables: every combination is tried (no rounding of a relaxed optimum);
* one continuous variable: a bounded scalar search — SCAN_POINTS points over the bounds,
  then bisection on the boundary between the best feasible point and its infeasible
  neighbour (the optimum of a sizing sits on a check), or scipy's bounded Brent search
  (minimize_scalar) when the best point lies inside the feasible range;
* several continuous variables: COBYLA (scipy.optimize) from the best feasible point of a
  Latin hypercube, on the least margin of the checks as its constraint;
* two objectives: NSGA-II (pymoo): the Pareto set of feasible designs.

The continuous optimum is then snapped to the tolerance's decimal step on its feasible side
(a spec reads 58.313 mm, not 58.31234567890123 mm) when the snapped design still passes.
Binding checks: those that fail one tolerance step (or one catalogue entry) beyond the
optimum in a direction that would improve the objective — what stops the optimizer.

size(study, evaluator=None) → results.SizeResult
Problem.evaluate(X) → Evaluated (objective, feasible, slack, failing ids per design)
"""
from __future__ import annotations

import itertools
import math
from dataclasses import field

import numpy as np

from ..records import dataclass

#: points of the first scan of a single continuous variable
SCAN_POINTS = 9
#: Latin-hypercube starts per continuous variable (several variables)
STARTS_PER_VARIABLE = 8
#: the most catalogue combinations tried
MAX_COMBINATIONS = 1000
#: the most evaluations of COBYLA per start
MAX_ITERATIONS = 200


@dataclass
class Evaluated:
    objective: np.ndarray        # [n, k] display units, sense applied (minimized)
    feasible: np.ndarray         # [n] every error check passes with its margin
    slack: np.ndarray            # [n] least margin beyond the required (negative: infeasible)
    failing: list                # [n] ids of the checks that fail (or miss their margin)
    results: list                # [n] {key: value} headline results
    margins: list                # [n] {id: margin}


def _margin_of(c, i) -> float:
    """A check's signed relative margin in design i: distance to its limit relative to
    |limit| (absolute at a zero limit), positive when it passes."""
    v, lim = c.value[i], c.limit[i]
    if not (math.isfinite(v) and math.isfinite(lim)):
        return math.nan
    scale = abs(lim) if lim != 0 else 1.0
    return (1.0 if c.passed[i] else -1.0) * abs(v - lim) / scale


@dataclass
class Problem:
    study: object
    evaluator: object = None     # X [n, d] SI → evaluate.Evaluation (default: the engine's)
    count: int = 0
    cache: dict = field(default_factory=dict)

    @property
    def vars(self):
        return self.study.design

    def _required(self, cid: str) -> float:
        import fnmatch

        need = [float(m) for pat, m in self.study.margin.items()
                if fnmatch.fnmatchcase(cid, pat)]
        return max(need) if need else 0.0

    def _evaluation(self, X):
        if self.evaluator is not None:
            return self.evaluator(X)
        from .engine import evaluate_chunk

        paths = [tuple(f.path for f in v.fields) for v in self.vars]
        return evaluate_chunk(self.study.base, paths, X, self.study.stages)

    def _design(self, ev, i, x):
        ok = bool(ev.valid[i]) and ev.errors[i] is None
        failing, margins, slack_fail, slack_pass = [], {}, [], []
        for c in ev.checks.values():
            if c.severity != "error" or not c.present[i]:
                continue
            m, need = _margin_of(c, i), self._required(c.id)
            margins[c.id] = m
            bad = (not c.passed[i] and not c.waived[i]) or (need > 0 and not m >= need)
            if bad:
                failing.append(c.id)
                slack_fail.append(m - need if math.isfinite(m) else -1.0)
            elif math.isfinite(m) and (m - need) > 0:
                slack_pass.append(m - need)
        slack = min(slack_fail) if slack_fail else (min(slack_pass) if slack_pass else 0.0)
        results = {k: float(ev.results[k][i]) for k in ev.results}
        feasible = ok and not failing
        return feasible, (slack if ok else -math.inf), failing, results, margins

    def objectives_of(self, results, x) -> list:
        out = []
        names = [v.name for v in self.vars]
        for key, sense in self.study.objectives:
            if key in names:
                j = names.index(key)
                val = _display(self.vars[j], x[j])
            else:
                val = results.get(key, math.nan)
            out.append(sense * val if math.isfinite(val) else math.inf)
        return out

    def evaluate(self, X) -> Evaluated:
        """The designs X ([n, d] SI), each evaluated once (cached by its values)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        todo = [i for i, x in enumerate(X) if tuple(x) not in self.cache]
        if todo:
            ev = self._evaluation(X[todo])
            self.count += len(todo)
            for k, i in enumerate(todo):
                self.cache[tuple(X[i])] = self._design(ev, k, X[i])
        rows = [self.cache[tuple(x)] for x in X]
        objective = np.array([self.objectives_of(r[3], x) for r, x in zip(rows, X)], dtype=float)
        return Evaluated(objective, np.array([r[0] for r in rows], dtype=bool),
                         np.array([r[1] for r in rows], dtype=float), [r[2] for r in rows],
                         [r[3] for r in rows], [r[4] for r in rows])


def _display(var, x) -> float:
    from ..units import to_unit

    return float(x) if var.unit == "-" else float(to_unit(float(x), var.unit))


def _si(var, shown) -> float:
    from ..units import si_factor

    return float(shown) if var.unit == "-" else float(shown) * si_factor(var.unit)


# --- one objective ------------------------------------------------------------------------
def _continuous(vars_):
    return [j for j, v in enumerate(vars_) if v.how == "bounds"]


def _combinations(vars_):
    cats = [list(v.params) if v.how == "catalogue" else [None] for v in vars_]
    return list(itertools.product(*cats))


def _point(vars_, combo, cont_values):
    x, it = [], iter(cont_values)
    for v, c in zip(vars_, combo):
        x.append(c if v.how == "catalogue" else next(it))
    return np.array(x, dtype=float)


def _bisect(problem, make, good, bad, xtol):
    """Bisection between a feasible ``good`` and an infeasible ``bad`` (scalars) to ``xtol``."""
    while abs(bad - good) > xtol:
        mid = 0.5 * (good + bad)
        if problem.evaluate(make(mid)).feasible[0]:
            good = mid
        else:
            bad = mid
    return good, bad


def _scalar(problem, combo, j):
    """The best feasible value of the one continuous variable j for a catalogue combination:
    (x, bracket) — bracket the infeasible point beyond it (None: an inside optimum)."""
    from scipy.optimize import minimize_scalar

    v = problem.vars[j]
    lo, hi = v.params
    xtol = problem.study.tolerance * (hi - lo)
    grid = np.linspace(lo, hi, SCAN_POINTS)
    make = lambda t: _point(problem.vars, combo, [t])  # noqa: E731
    ev = problem.evaluate(np.stack([make(t) for t in grid]))
    f = np.where(ev.feasible, ev.objective[:, 0], np.inf)
    if not np.isfinite(f).any():
        return None, None
    b = int(np.argmin(f))
    for nb in (b - 1, b + 1):
        if 0 <= nb < len(grid) and not ev.feasible[nb] \
                and ev.objective[nb, 0] <= ev.objective[b, 0]:
            good, bad = _bisect(problem, make, grid[b], grid[nb], xtol)
            return good, bad
    a, c = grid[max(b - 1, 0)], grid[min(b + 1, len(grid) - 1)]
    if a == c:
        return grid[b], None

    def fun(t):
        e = problem.evaluate(make(t))
        return e.objective[0, 0] if e.feasible[0] else math.inf

    r = minimize_scalar(fun, bounds=(a, c), method="bounded", options={"xatol": xtol})
    best = r.x if math.isfinite(r.fun) and r.fun <= f[b] else grid[b]
    return best, None


def _several(problem, combo, cont):
    """COBYLA from the best feasible start of a Latin hypercube (normalized variables)."""
    from scipy.optimize import minimize

    from .sampling import latin_hypercube

    vs = [problem.vars[j] for j in cont]
    lo = np.array([v.params[0] for v in vs])
    span = np.array([v.params[1] - v.params[0] for v in vs])
    to_x = lambda u: _point(problem.vars, combo, lo + np.clip(u, 0, 1) * span)  # noqa: E731
    U = latin_hypercube(STARTS_PER_VARIABLE * len(cont), len(cont), problem.study.seed)
    ev = problem.evaluate(np.stack([to_x(u) for u in U]))
    f = np.where(ev.feasible, ev.objective[:, 0], np.inf)
    if not np.isfinite(f).any():
        return None
    u0 = U[int(np.argmin(f))]
    obj = lambda u: float(problem.evaluate(to_x(u)).objective[0, 0])  # noqa: E731
    slack = lambda u: float(problem.evaluate(to_x(u)).slack[0])  # noqa: E731
    r = minimize(obj, u0, method="COBYLA", constraints=[{"type": "ineq", "fun": slack}],
                 bounds=[(0.0, 1.0)] * len(cont),
                 options={"rhobeg": 0.1, "tol": problem.study.tolerance,
                          "maxiter": MAX_ITERATIONS})
    cand = [to_x(r.x), to_x(u0)]
    e = problem.evaluate(np.stack(cand))
    return cand[0] if e.feasible[0] and e.objective[0, 0] <= e.objective[1, 0] else cand[1]


def _snap(problem, x, bracket, j):
    """x (SI) rounded to the tolerance's decimal step in display units, away from the
    infeasible ``bracket``; the snapped value when it is still feasible."""
    v = problem.vars[j]
    step_abs = _display(v, problem.study.tolerance * (v.params[1] - v.params[0]))
    if not step_abs > 0:
        return x
    step = 10.0 ** math.floor(math.log10(step_abs))
    shown = _display(v, x[j])
    away = math.floor if bracket is None or bracket > x[j] else math.ceil
    snapped = round(away(shown / step) * step, 12)
    lo, hi = (_display(v, p) for p in v.params)
    if not lo <= snapped <= hi:
        return x
    y = x.copy()
    y[j] = _si(v, snapped)
    return y if problem.evaluate(y).feasible[0] else x


def _probes(problem, x):
    """Designs one step beyond ``x`` in each variable (tolerance step; the next catalogue
    entry), both ways."""
    out = []
    for j, v in enumerate(problem.vars):
        if v.how == "catalogue":
            vals = sorted(set(v.params))
            k = vals.index(x[j])
            steps = [vals[k - 1]] if k > 0 else []
            steps += [vals[k + 1]] if k + 1 < len(vals) else []
        else:
            d = problem.study.tolerance * (v.params[1] - v.params[0])
            steps = [t for t in (x[j] - d, x[j] + d) if v.params[0] <= t <= v.params[1]]
        for t in steps:
            y = x.copy()
            y[j] = t
            out.append(y)
    return out


def binding(problem, x) -> list[str]:
    """The checks that fail one step beyond the optimum where the objective would improve."""
    probes = _probes(problem, x)
    if not probes:
        return []
    here = problem.evaluate(x)
    ev = problem.evaluate(np.stack(probes))
    out = []
    for i in range(len(probes)):
        if not ev.feasible[i] and np.all(ev.objective[i] <= here.objective[0]) \
                and np.any(ev.objective[i] < here.objective[0]):
            out += [c for c in ev.failing[i] if c not in here.failing[0] and c not in out]
    return out


def optimum_one(problem):
    """(x, bracket, method) of one objective; x None when no design is feasible."""
    vars_ = problem.vars
    cont = _continuous(vars_)
    combos = _combinations(vars_)
    if len(combos) > MAX_COMBINATIONS:
        raise ValueError(f"{len(combos)} catalogue combinations are more than "
                         f"{MAX_COMBINATIONS}: fewer entries")
    found = []
    if not cont:
        X = np.stack([_point(vars_, c, []) for c in combos])
        ev = problem.evaluate(X)
        f = np.where(ev.feasible, ev.objective[:, 0], np.inf)
        return (X[int(np.argmin(f))] if np.isfinite(f).any() else None), None, "enumeration"
    for combo in combos:
        if len(cont) == 1:
            t, bracket = _scalar(problem, combo, cont[0])
            if t is not None:
                found.append((_point(vars_, combo, [t]), bracket))
        else:
            x = _several(problem, combo, cont)
            if x is not None:
                found.append((x, None))
    if not found:
        return None, None, _method(cont, combos)
    ev = problem.evaluate(np.stack([x for x, _ in found]))
    x, bracket = found[int(np.argmin(ev.objective[:, 0]))]
    if len(cont) == 1:
        x = _snap(problem, x, None if bracket is None else bracket, cont[0])
    return x, bracket, _method(cont, combos)


def _method(cont, combos) -> str:
    what = ("a scan of the bounds, then bisection on the binding check (or a bounded Brent "
            "search inside)" if len(cont) == 1 else
            "COBYLA from the best feasible point of a Latin hypercube")
    return (f"every catalogue combination ({len(combos)}); " if len(combos) > 1 else "") + what


# --- two objectives -----------------------------------------------------------------------
def pareto_set(problem):
    """NSGA-II (pymoo) over the normalized variables (a catalogue as its index): the
    feasible non-dominated designs, [n, d] SI, sorted by the first objective."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem as MooProblem
    from pymoo.optimize import minimize

    vars_ = problem.vars

    def to_x(U):
        X = np.empty_like(U)
        for j, v in enumerate(vars_):
            if v.how == "catalogue":
                idx = np.minimum((U[:, j] * len(v.params)).astype(int), len(v.params) - 1)
                X[:, j] = np.asarray(v.params)[idx]
            else:
                X[:, j] = v.params[0] + U[:, j] * (v.params[1] - v.params[0])
        return X

    class _P(MooProblem):
        def __init__(self):
            super().__init__(n_var=len(vars_), n_obj=2, n_ieq_constr=1, xl=0.0, xu=1.0)

        def _evaluate(self, U, out, *args, **kwargs):
            ev = problem.evaluate(to_x(U))
            out["F"] = np.where(np.isfinite(ev.objective), ev.objective, 1e300)
            out["G"] = np.where(ev.feasible, -np.maximum(ev.slack, 0.0), 1.0 - np.minimum(
                np.where(np.isfinite(ev.slack), ev.slack, -1.0), 0.0))[:, None]

    opt = problem.study.optimizer
    res = minimize(_P(), NSGA2(pop_size=opt.population), ("n_gen", opt.generations),
                   seed=problem.study.seed, verbose=False)
    if res.X is None:
        return np.zeros((0, len(vars_)))
    X = to_x(np.atleast_2d(res.X))
    ev = problem.evaluate(X)
    X = X[ev.feasible]
    X = np.unique(X, axis=0)
    order = np.argsort(problem.evaluate(X).objective[:, 0], kind="stable") if len(X) else []
    return X[order]


# --- the result ---------------------------------------------------------------------------
def _inputs(problem, x) -> dict:
    return {v.name: _display(v, x[j]) for j, v in enumerate(problem.vars)}


def _tolerance(problem) -> dict:
    out = {}
    for v in problem.vars:
        if v.how == "catalogue":
            out[v.name] = {"catalogue": True, "unit": v.unit}
        else:
            span = v.params[1] - v.params[0]
            out[v.name] = {"abs": _display(v, problem.study.tolerance * span), "unit": v.unit,
                           "relative": problem.study.tolerance}
    return out


def _record(problem, x) -> dict:
    """{inputs, results, binding, margins, objective} of one design."""
    ev = problem.evaluate(x)
    bind = binding(problem, x)
    return {"inputs": _inputs(problem, x), "results": ev.results[0], "binding": bind,
            "margins": {c: ev.margins[0].get(c) for c in bind},
            "objective": [s * f for (_, s), f in zip(problem.study.objectives, ev.objective[0])]}


def size(study, evaluator=None):
    """The study's optimum (one objective) or Pareto set (two), as a SizeResult."""
    from ..results import SizeResult
    from .engine import engine_name

    problem = Problem(study, evaluator)
    summary = {"study": {"path": study.path, "spec": study.base.path, "stages": study.stages,
                         "engine": engine_name(study.stages), "seed": study.seed},
               "objectives": [{"result": k, "sense": "minimize" if s > 0 else "maximize"}
                              for k, s in study.objectives],
               "variables": [{"name": v.name, "paths": [f.path for f in v.fields],
                              "unit": v.unit, "how": v.how,
                              "values": [_display(v, p) for p in v.params]} for v in study.design],
               "margin": dict(study.margin), "tolerance": _tolerance(problem)}
    trace = {}
    if len(study.objectives) == 1:
        x, _, method = optimum_one(problem)
        summary["method"] = method
        summary["optimum"] = _record(problem, x) if x is not None else None
        trace["x"] = x
    else:
        X = pareto_set(problem)
        summary["method"] = (f"NSGA-II (pymoo), population {study.optimizer.population}, "
                             f"{study.optimizer.generations} generations, seed {study.seed}")
        summary["optimum"] = None
        ev = problem.evaluate(X) if len(X) else None
        summary["pareto_set"] = [{"inputs": _inputs(problem, x), "results": ev.results[i]}
                                 for i, x in enumerate(X)]
        trace["X"] = X
    summary["evaluations"] = problem.count
    trace["evaluated"] = [(k, r[0], problem.objectives_of(r[3], np.array(k)))
                          for k, r in problem.cache.items()]
    return SizeResult(summary, trace)
