"""The designs of a study: one row of SI values per design, the same for the same study and
seed on any machine.

grid         every combination of each input's values (a range: n points lo … hi), the
             first input varying slowest
lhs          Latin hypercube (one draw per stratum, seeded), through each input's distribution
montecarlo   independent draws (numpy's PCG64, seeded)
sobol        Saltelli's scheme through SALib (first and total order): N·(d + 2) designs

An input's distribution maps a uniform u in (0, 1) onto its values (inverse CDF): values are
equally likely, a range is uniform, normal, truncnormal, lognormal (mean and sd of the value
itself) and triangular are the textbook distributions (inverse CDFs in closed form through
the normal's).

designs(study)      → array [N, d] (SI), d = len(study.vary)
unit_samples(study) → array [N, d] in (0, 1) (the draws before the distributions)
transform(var, u)   → SI values of one input
"""
from __future__ import annotations

import math

import numpy as np

#: uniform draws are kept this far inside (0, 1): an inverse CDF at 0 or 1 is ±inf
U_EDGE = 1e-12


def _triangular(u, lo, mode, hi):
    """Inverse CDF of the triangular distribution (closed form)."""
    c = (mode - lo) / (hi - lo)
    left = lo + np.sqrt(u * (hi - lo) * (mode - lo))
    right = hi - np.sqrt((1 - u) * (hi - lo) * (hi - mode))
    return np.where(u < c, left, right)


def transform(var, u):
    """SI values of ``var`` (load.Var) for uniform draws ``u`` in (0, 1): inverse CDFs in
    closed form through the normal's (scipy.special.ndtri; scipy.stats is not imported, it
    costs seconds of a sweep's start-up; scipy.special only for the distributions that need
    it)."""
    u = np.clip(np.asarray(u, dtype=float), U_EDGE, 1 - U_EDGE)
    p = var.params
    if var.how in ("values", "catalogue"):
        idx = np.minimum((u * len(p)).astype(int), len(p) - 1)
        return np.asarray(p, dtype=float)[idx]
    if var.how in ("range", "uniform", "bounds"):
        return p[0] + u * (p[1] - p[0])
    from scipy.special import ndtr, ndtri

    if var.how == "normal":
        return p[0] + p[1] * ndtri(u)
    if var.how == "truncnormal":
        mean, sd, lo, hi = p
        a, b = ndtr((lo - mean) / sd), ndtr((hi - mean) / sd)
        return np.clip(mean + sd * ndtri(a + u * (b - a)), lo, hi)
    if var.how == "lognormal":
        mean, sd = p
        s2 = math.log1p((sd / mean) ** 2)
        return np.exp(math.log(mean) - s2 / 2 + math.sqrt(s2) * ndtri(u))
    if var.how == "triangular":
        return _triangular(u, *p)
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
        return latin_hypercube(n, d, study.seed)
    if study.method == "sobol":
        import warnings

        from SALib.sample import sobol

        problem = salib_problem(study)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return sobol.sample(problem, n, calc_second_order=False, scramble=True,
                                seed=study.seed)
    raise ValueError(f"method {study.method!r} draws no samples")


def latin_hypercube(n: int, d: int, seed: int) -> np.ndarray:
    """n draws in d dimensions, one in each of the n strata of every dimension (McKay,
    Beckman & Conover 1979): column j is (a random permutation of 0 … n−1 + a uniform
    jitter) / n, from numpy's PCG64 seeded with ``seed``."""
    rng = np.random.default_rng(seed)
    out = np.empty((n, d))
    for j in range(d):
        out[:, j] = (rng.permutation(n) + rng.random(n)) / n
    return out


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
