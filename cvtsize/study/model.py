"""The study file's structure: pydantic models (its JSON Schema, `cvtsize schema --study`).

What the models check: the keys and their types.  What they cannot (a spec path, a value in
the field's units and physical range, a distribution that is not degenerate, the number of
designs, an objective that names a result) is checked by study/load.py at the key's line.

StudyFile      the whole file
Variable       one entry of ``vary:`` (values, range, or a distribution; ``paths`` links one
               value to several spec paths)
DesignVariable one entry of ``design:`` (``bounds`` or a ``catalogue``)
json_schema()  → dict, draft-07
"""
# no `from __future__ import annotations`: pydantic reads the annotations

from typing import Annotated, Literal, Optional, Union

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, StrictFloat, StrictInt, StrictStr

#: the most designs one study may run (grid points, samples, or Saltelli's N·(d + 2)); far
#: beyond it a study is a mistake: 10⁶ rows of a few hundred columns are gigabytes
MAX_DESIGNS = 1_000_000

#: points of a ``range`` in a grid when ``n`` is not given
GRID_POINTS = 5

#: a quantity as written in a spec: a bare number (the field's default unit) or "20 kW"
Num = Union[StrictFloat, StrictInt, StrictStr]


def _real(v):
    if isinstance(v, bool):
        raise ValueError(f"expected a number, got {v!r}")
    return v


#: a plain number (YAML reads 1e-3 as text: it is read as the number it spells)
Real = Annotated[float, BeforeValidator(_real)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Normal(_Strict):
    mean: Num = Field(description="Mean (the spec's units)")
    sd: Num = Field(description="Standard deviation (> 0, the spec's units)")


class TruncNormal(_Strict):
    mean: Num = Field(description="Mean of the untruncated normal")
    sd: Num = Field(description="Its standard deviation (> 0)")
    lo: Num = Field(description="Lower truncation")
    hi: Num = Field(description="Upper truncation (> lo)")


class LogNormal(_Strict):
    mean: Num = Field(description="Mean of the value itself (> 0)")
    sd: Num = Field(description="Standard deviation of the value itself (> 0)")


class Triangular(_Strict):
    lo: Num
    mode: Num = Field(description="The most likely value (lo ≤ mode ≤ hi)")
    hi: Num


_PATHS = Field(None, min_length=1, max_length=50,
               description="Linked variable: the spec paths that all take this one value (the "
                           "key is then a name); omit when the key is the spec path itself")


class Variable(_Strict):
    """One varied input: exactly one of values, range, uniform, normal, truncnormal,
    lognormal, triangular."""

    paths: Optional[list[StrictStr]] = _PATHS
    values: Optional[list[Num]] = Field(None, min_length=1, max_length=10_000,
                                        description="These values (grid: each; sampling: "
                                                    "equally likely)")
    range: Optional[list[Num]] = Field(None, min_length=2, max_length=2,
                                       description="[lo, hi]: a grid's n points from lo to hi; "
                                                   "sampled uniformly otherwise")
    n: Optional[StrictInt] = Field(None, ge=2, le=MAX_DESIGNS,
                                   description=f"Grid points of a range (default {GRID_POINTS})")
    uniform: Optional[list[Num]] = Field(None, min_length=2, max_length=2,
                                         description="[lo, hi], uniformly distributed")
    normal: Optional[Normal] = None
    truncnormal: Optional[TruncNormal] = None
    lognormal: Optional[LogNormal] = None
    triangular: Optional[Triangular] = None


class DesignVariable(_Strict):
    """One design variable of `cvtsize size`: bounds (continuous) or a catalogue."""

    paths: Optional[list[StrictStr]] = _PATHS
    bounds: Optional[list[Num]] = Field(None, min_length=2, max_length=2,
                                        description="[lo, hi] searched continuously")
    catalogue: Optional[list[Num]] = Field(None, min_length=1, max_length=1000,
                                           description="The values to choose from (every one "
                                                       "is tried)")


class ParetoAxis(_Strict):
    minimize: Optional[StrictStr] = None
    maximize: Optional[StrictStr] = None


class Optimizer(_Strict):
    """pymoo's NSGA-II for two objectives."""

    population: StrictInt = Field(24, ge=4, le=10_000)
    generations: StrictInt = Field(12, ge=1, le=10_000)


class StudyFile(_Strict):
    """A design study over one base spec (`cvtsize sweep`, `cvtsize size`)."""

    spec: StrictStr = Field(min_length=1, description="The base spec, relative to this file")
    method: Literal["grid", "lhs", "sobol", "montecarlo"] = "grid"
    samples: Optional[StrictInt] = Field(
        None, ge=1, le=MAX_DESIGNS, description="Designs drawn (lhs, montecarlo); sobol: N "
        "of Saltelli's N·(d + 2) designs, a power of two")
    seed: StrictInt = Field(0, ge=0, le=2**32 - 1, description="Seed of every random draw")
    stages: Literal["static", "all"] = Field(
        "static", description="static: kinematics … hydraulics; all: with control and the "
        "drive-cycle simulation (per design)")
    vary: Optional[dict[str, Variable]] = Field(None, description="The inputs a sweep varies, "
                                                "by spec path (or a name with paths:)")
    map: Optional[list[StrictStr]] = Field(None, min_length=2, max_length=2,
                                           description="The two vary inputs of the pass/fail "
                                                       "map (default: the first two)")
    pareto: Optional[list[ParetoAxis]] = Field(None, min_length=2, max_length=2,
                                               description="The two results of the Pareto "
                                                           "figure, each minimize: or maximize:")
    design: Optional[dict[str, DesignVariable]] = Field(None, description="`cvtsize size`: "
                                                        "the design variables")
    minimize: Optional[Union[StrictStr, list[StrictStr]]] = Field(
        None, description="`cvtsize size`: the result(s) to minimize (one, or two for a Pareto "
        "set)")
    maximize: Optional[Union[StrictStr, list[StrictStr]]] = Field(
        None, description="`cvtsize size`: the result(s) to maximize")
    margin: dict[str, Annotated[Real, Field(ge=0, le=10)]] = Field(
        {}, description="`cvtsize size`: a relative margin every error check of a family (an "
        "id or pattern: clamping.safety.*) keeps beyond passing")
    tolerance: Real = Field(
        1e-4, gt=0, le=0.1, description="`cvtsize size`: the optimizer's tolerance on each "
        "variable, relative to its bounds' span")
    optimizer: Optimizer = Optimizer()


def json_schema() -> dict:
    """The study file's JSON Schema (draft-07, as `cvtsize schema` writes the spec's)."""
    from .. import __version__
    from ..spec.schema import SCHEMA_URL

    from .headline import keys

    schema = _draft7(StudyFile.model_json_schema(mode="validation"))
    results = ", ".join(keys("all"))
    for k in ("minimize", "maximize"):
        schema["properties"][k]["description"] += f" — a result ({results}) or a design variable"
    return {"$schema": SCHEMA_URL, "title": f"cvtsize study file (cvtsize {__version__})",
            **{k: v for k, v in schema.items() if k != "title"}}


def _draft7(node):
    """pydantic's 2020-12 ``$defs`` as draft-07 ``definitions``."""
    if isinstance(node, dict):
        out = {("definitions" if k == "$defs" else k): _draft7(v) for k, v in node.items()}
        if isinstance(out.get("$ref"), str):
            out["$ref"] = out["$ref"].replace("#/$defs/", "#/definitions/")
            if len(out) > 1:   # draft-07 ignores a $ref's siblings: keep them through allOf
                return {**{k: v for k, v in out.items() if k != "$ref"},
                        "allOf": [{"$ref": out["$ref"]}]}
        return out
    if isinstance(node, list):
        return [_draft7(v) for v in node]
    return node
