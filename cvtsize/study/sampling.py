"""The designs of a study: one row of SI values per design, the same for the same study and
seed on any machine.

grid         every combination of each input's values (a range: n points lo … hi), the
             first input varying slowest
lhs          Latin hypercube (scipy.stats.qmc, seeded), through each input's distribution
montecarlo   independent draws (numpy's PCG64, seeded)
sobol        Saltelli's scheme through SALib (first and total order): N·(d + 2) designs

An input's distribution maps a uniform u in (0, 1) onto its values (inverse CDF): values are
equally likely, a range is uniform, normal, truncnormal, lognormal (mean and sd of the value
itself) and triangular are scipy.stats' distributions.

designs(study)      → array [N, d] (SI), d = len(study.vary)
unit_samples(study) → array [N, d] in (0, 1) (the draws before the distributions)
transform(var, u)   → SI values of one input
"""
from __future__ import annotations

import math

import numpy as np

#: uniform draws are kept this far inside (0, 1): an inverse CDF at 0 or 1 is ±inf
U_EDGE = 1e-12


def transform(var, u):
    """SI values of ``var`` (load.Var) for uniform draws ``u`` in (0, 1)."""
    from scipy import stats

    u = np.clip(np.asarray(u, dtype=float), U_EDGE, 1 - U_EDGE)
    p = var.params
    if var.how in ("values", "catalogue"):
        idx = np.minimum((u * len(p)).astype(int), len(p) - 1)
        return np.asarray(p, dtype=float)[idx]
    if var.how in ("range", "uniform", "bounds"):
        return p[0] + u * (p[1] - p[0])
    if var.how == "normal":
        return stats.norm.ppf(u, loc=p[0], scale=p[1])
    if var.how == "truncnormal":
        mean, sd, lo, hi = p
        return stats.truncnorm.ppf(u, (lo - mean) / sd, (hi - mean) / sd, loc=mean, scale=sd)
    if var.how == "lognormal":
        mean, sd = p
        s2 = math.log1p((sd / mean) ** 2)
        return stats.lognorm.ppf(u, math.sqrt(s2), scale=math.exp(math.log(mean) - s2 / 2))
    if var.how == "triangular":
        lo, mode, hi = p
        return stats.triang.ppf(u, (mode - lo) / (hi - lo), loc=lo, scale=hi - lo)
    raise ValueError(f"unknown distribution {var.how!r}")


def _grid(vary) -> np.ndarray:
    axes = [np.asarray(v.params, dtype=float) if v.how == "values"
            else np.linspace(v.params[0], v.params[1], v.n) for v in vary]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=1)


def unit_samples(study) -> np.ndarray:
    """The uniform draws of a sampling method, [N, d] in (0, 1)."""
    d, n = len(study.vary), study.samples
    if study.method == "montecarlo":
        return np.random.default_rng(study.seed).random((n, d))
    if study.method == "lhs":
        from scipy.stats import qmc

        return qmc.LatinHypercube(d, seed=np.random.default_rng(study.seed)).random(n)
    if study.method == "sobol":
        import warnings

        from SALib.sample import sobol

        problem = salib_problem(study)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return sobol.sample(problem, n, calc_second_order=False, scramble=True,
                                seed=study.seed)
    raise ValueError(f"method {study.method!r} draws no samples")


def salib_problem(study) -> dict:
    """SALib's problem on the unit cube (the distributions are applied by ``transform``)."""
    return {"num_vars": len(study.vary), "names": [v.name for v in study.vary],
            "bounds": [[0.0, 1.0]] * len(study.vary)}


def designs(study) -> np.ndarray:
    """Every design of the study: [N, d] SI values, in design-index order."""
    if not study.vary:
        return np.zeros((1, 0))
    if study.method == "grid":
        return _grid(study.vary)
    u = unit_samples(study)
    return np.stack([transform(v, u[:, j]) for j, v in enumerate(study.vary)], axis=1)
