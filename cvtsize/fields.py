"""Spec field building blocks: quantity fields with units and ranges, the strict base model.

Q(kind, description, gt=, ge=, lt=, le=)   a float field of a unit kind (units.KINDS): a bare
                                          number in the kind's default unit or "3000 rpm";
                                          bounds in SI, reported in the field's own unit
Section, Field                             the section base (cvtsize/section/): unknown keys
                                          are errors, frozen; a field's default, constraints
field_metadata(info), usual_of(info), unit_of(info), bounds_of(info)   what a declared field
                                          carries (Bounds: its possible range, element-wise)

Kept apart from spec/model.py so that model families (cvtsize/models/) can declare their
own spec sections without importing the whole spec.
"""
# no `from __future__ import annotations`: the sections read their annotations as objects

import math
import typing
from typing import Annotated, Literal, Optional

from .records import dataclass
from .section import Field, Quantity, Section
from .units import KINDS, PHYSICAL, USUAL, UnitError, parse_quantity, pretty, si_factor

DEG = math.pi / 180
RPM = 2 * math.pi / 60


@dataclass(frozen=True)
class Usual:
    """The usual engineering range of a field (SI) and where it comes from: a value outside
    is a model-validity warning (stages/plausibility.py), not an error."""
    lo: float | None
    hi: float | None
    source: str
    section_inert = True     # read by plausibility, not by validation (cvtsize/section/)


@dataclass(frozen=True)
class Bounds:
    """A quantity field's physically possible range (SI), as its validator enforces it: finite,
    |x| ≤ cap, not vanishingly small where > 0 is asked, and the field's own bounds."""
    kind: str
    cap: float
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    section_inert = True     # what Q's parser enforces; the metadata itself validates nothing

    def holds(self, x):
        """Element-wise over arrays of values (a batch of designs): True where a value passes."""
        ok = ((x - x) == 0) & (abs(x) <= self.cap)          # finite, within the kind's cap
        if self.gt == 0:
            ok = ok & ~((0 < x) & (x < self.cap * 1e-15))
        for bound, passes in ((self.gt, lambda b: x > b), (self.ge, lambda b: x >= b),
                              (self.lt, lambda b: x < b), (self.le, lambda b: x <= b)):
            if bound is not None:
                ok = ok & passes(bound)
        return ok


def bounds_of(info) -> "Bounds | None":
    """The field's physically possible range (a Q field), or None."""
    return next((m for m in field_metadata(info) if isinstance(m, Bounds)), None)


def field_metadata(info):
    """Every metadata item of a declared field (section.FieldInfo), its own first, then those
    of the types it wraps (``Optional[Q(...)]``, ``list[Q(...)]``), depth first."""
    yield from info.metadata

    def inner(annotation):
        for a in typing.get_args(annotation):
            yield from getattr(a, "__metadata__", ())
            yield from inner(a)

    yield from inner(info.annotation)


def usual_of(info) -> "Usual | None":
    """The field's usual engineering range (Q(..., usual=)), or None."""
    return next((m for m in field_metadata(info) if isinstance(m, Usual)), None)


def unit_of(info) -> str:
    """The unit a bare number of the field is read in (its schema's x-unit), or ""."""
    for m in field_metadata(info):
        schema = getattr(m, "json_schema", None)
        if isinstance(schema, dict) and "x-unit" in schema:
            return schema["x-unit"]
    return ""


def Q(kind: str, description: str, *, gt=None, ge=None, lt=None, le=None, why: str = "",
      usual=None, source: str = ""):
    """A quantity field of ``kind`` (see units.KINDS); bounds are given in SI.

    Two ranges, next to the field: the physically possible one — ``gt``/``ge``/``lt``/``le``
    within the kind's PHYSICAL magnitude — outside which the spec is an error (exit 2),
    checked in the validator so that a violation is reported in the field's own unit ("must
    be below 45 deg", not "less than 0.785"; ``why`` is appended, e.g. the physics a bound
    stands for); and ``usual`` = (lo, hi), the engineering range with its ``source``, outside
    which the run warns.
    """
    default_unit = KINDS[kind][1]
    f = si_factor(default_unit) if default_unit != "-" else 1.0
    shown = "" if default_unit == "-" else f" {default_unit}"

    cap = PHYSICAL[kind]

    def _parse(v):
        try:
            x = parse_quantity(v, kind)
        except UnitError as exc:
            raise ValueError(str(exc)) from None
        if abs(x) > cap:
            raise ValueError(f"{x / f:g}{shown} is not physically possible for a CVT system (at "
                             f"most {cap / f:g}{shown} for any "
                             f"{'plain number' if kind == 'dimensionless' else kind.replace('_', ' ')})")
        if gt == 0 and 0 < x < cap * 1e-15:   # a positive quantity, vanishingly small
            raise ValueError(f"{x / f:g}{shown} is too small to be physically meaningful here "
                             f"(at least {cap * 1e-15 / f:g}{shown})")
        for bound, ok, word in ((gt, lambda b: x > b, "greater than"),
                                (ge, lambda b: x >= b, "at least"),
                                (lt, lambda b: x < b, "below"),
                                (le, lambda b: x <= b, "at most")):
            if bound is not None and not ok(bound):
                raise ValueError(f"must be {word} {bound / f:g}{shown} (got {x / f:g}{shown})"
                                 + (f": {why}" if why else ""))
        return x

    limits = ", ".join(f"{w} {b / f:g}{shown}" for b, w in ((gt, ">"), (ge, "≥"), (lt, "<"), (le, "≤"))
                       if b is not None)
    desc = (f"{description} [{pretty(default_unit)}; a bare number is read in {default_unit}]"
            + (f" ({limits})" if limits else ""))
    number = {"type": "number"}   # a bare number is in the default unit: its range applies
    for key, b in (("exclusiveMinimum", gt), ("minimum", ge), ("exclusiveMaximum", lt),
                   ("maximum", le)):
        if b is not None:
            number[key] = float(f"{b / f:.12g}")
    schema = {
        "anyOf": [
            number,
            {"type": "string", "pattern": r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*\S.*$"},
        ],
        "description": desc,
        "x-unit": default_unit,
        "x-kind": kind,
    }
    if usual is None:   # the kind's usual magnitude
        u = Usual(-USUAL[kind], USUAL[kind], f"the usual magnitude of a "
                  f"{kind.replace('_', ' ')} in CVT systems")
    else:
        u = Usual(usual[0], usual[1], source or "engineering practice")
    schema["x-usual"] = [None if b is None else float(f"{b / f:.12g}") for b in (u.lo, u.hi)]
    return Annotated[float, Quantity(_parse, desc, schema), u, Bounds(kind, cap, gt, ge, lt, le)]


@dataclass(frozen=True)
class FittedOn:
    """What a model was fitted on, or derived for (its provenance; re-exported by
    cvtsize.models).  ``None`` means "not restricted" (or not given by the source).  Ranges are (lo, hi) in SI: ratio and Ψ_s [-], the running radii
    the variator spans [m], its centre distance [m], its half sheave angle [rad]."""

    source: str
    variator_type: str | None = None        # "chain" | "pushbelt" | None (any)
    ratio: tuple[float, float] | None = None
    psi: tuple[float, float] | None = None
    variator: str | None = None             # the named variator it was measured on
    radius: tuple[float, float] | None = None
    centre_distance: tuple[float, float] | None = None
    half_sheave_angle: tuple[float, float] | None = None

    def differences(self, v) -> list[str]:
        """What differs between this declaration and a variator spec ``v`` (its type, name,
        running radii, centre distance, β): each a phrase naming both values.  An unnamed
        variator is compared by type and geometry only.  Ranges are compared as given
        (inclusive, no tolerance)."""
        out = []
        if self.variator_type is not None and v.type != self.variator_type:
            out.append(f"fitted on a {self.variator_type}, used on a {v.type}")
        if self.variator and v.name and v.name != self.variator:
            out.append(f"fitted on the {self.variator}, not on '{v.name}'")
        for what, (lo, hi), fit, unit, f in self._spans(v):
            if fit is not None and _outside(lo, hi, fit):
                out.append(f"{what} {_span(lo, hi, unit, f)} (fitted on {_span(*fit, unit, f)})")
        return out

    def differs(self, v):
        """Whether ``differences(v)`` has any: a bool, or an array over a batch of designs
        (numeric values of ``v`` as arrays)."""
        out = (self.variator_type is not None and v.type != self.variator_type) or \
            bool(self.variator and v.name and v.name != self.variator)
        for _, (lo, hi), fit, _, _ in self._spans(v):
            if fit is not None:
                out = out | _outside(lo, hi, fit)
        return out

    def _spans(self, v):
        return (("running radii", (v.radius_min, v.radius_max), self.radius, "mm", ".3g"),
                ("centre distance", (v.centre_distance,) * 2, self.centre_distance, "mm", ".3g"),
                ("β", (v.half_sheave_angle,) * 2, self.half_sheave_angle, "deg", ".3g"))


def _outside(lo, hi, fit):
    """lo … hi reaches outside fit[0] … fit[1] (inclusive, no tolerance; element-wise)."""
    return (lo < fit[0]) | (fit[1] < hi)


def _span(lo, hi, unit, f) -> str:
    from .units import fmt, num

    return fmt(lo, unit, f) if lo == hi else f"{num(lo, unit, f)} … {fmt(hi, unit, f)}"


class FittedOnSpec(Section):
    """What a model's constants were fitted on (its provenance); a model used outside it is a
    model-validity warning."""

    source: str = Field(min_length=1, description="Where the constants come from (a test, a "
                        "paper, an equation)")
    variator_type: Optional[Literal["chain", "pushbelt"]] = Field(
        None, description="The variator type they were measured on (omit: any)")
    ratio: Optional[list[Q("dimensionless", "Ratio range [lo, hi] they were fitted over", gt=0)]] = \
        Field(None, min_length=2, max_length=2)
    psi: Optional[list[Q("dimensionless", "Ψ_s range [lo, hi] they were fitted over", gt=0)]] = \
        Field(None, min_length=2, max_length=2)
    variator: Optional[str] = Field(None, min_length=1, description="The named variator they "
                                    "were measured on (omit: not said)")
    radius: Optional[list[Q("length", "Running radii [lo, hi] of that variator", gt=0)]] = \
        Field(None, min_length=2, max_length=2)
    centre_distance: Optional[list[Q("length", "Its centre distance [lo, hi] (one value: "
                                               "[a, a])", gt=0)]] = \
        Field(None, min_length=2, max_length=2)
    half_sheave_angle: Optional[list[Q("angle", "Its half sheave angle β [lo, hi]", gt=0)]] = \
        Field(None, min_length=2, max_length=2)

    def as_fitted_on(self):
        def span(x):
            return tuple(x) if x else None

        return FittedOn(self.source, self.variator_type, span(self.ratio), span(self.psi),
                        self.variator, span(self.radius), span(self.centre_distance),
                        span(self.half_sheave_angle))
