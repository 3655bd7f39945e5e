"""Units at the edges: reading spec quantities into SI, converting results out.

Inside cvtsize every number is SI (rad/s, m, N, N·m, Pa, W, m³/s, rad).  This
module is the only place that knows about other units.

Functions
---------
parse_quantity(value, kind)   spec value (bare number or "3000 rpm") → SI float
to_unit(x, unit)              SI value(s) → value(s) in a display unit
json_suffix(unit)             JSON key suffix of a display unit ("" for plain SI)
fmt(x, unit, spec)            an SI value as text in a display unit, with the unit ("550 rpm")
num(x, unit, spec)            the same number without the unit

Reading rules
-------------
* A bare number is read in the field's documented default unit (KINDS).
* A string "<number> <unit>" is converted with pint and refused when its
  dimension does not match the field's kind.  Common unit spellings are
  served from a table (``_FAST``) whose factors are checked against pint by
  the test-suite; anything else goes to pint itself, imported lazily so that
  start-up does not pay for its registry.
* Shaft speeds and accelerations: pint treats ``Hz`` as ``rad/s`` (both are
  1/s once the dimensionless radian is dropped).  For a shaft speed that is a
  trap: "50 Hz" on a generator shaft means 50 revolutions per second
  (3000 rpm), not 50 rad/s (477 rpm).  cvtsize therefore reads any
  angular-speed unit that carries no angle (Hz, 1/s, 1/min, kHz) as
  *revolutions* per time, i.e. multiplies by 2π; units that carry an angle
  (rpm, rad/s, deg/s, rps) convert as pint says.
"""
from __future__ import annotations

import functools
import math
import re

import numpy as np

from .unit_grammar import UnitError   # one error type for every unit problem
from .unit_grammar import pretty  # noqa: F401 - defined without numpy, for report/tables.py

TWO_PI = 2.0 * math.pi

# kind → (dimension signature, default unit of a bare number, description)
# dimension signature: sorted tuple of (base dimension, exponent)
_D = lambda **k: tuple(sorted((f"[{n}]", e) for n, e in k.items() if e))  # noqa: E731

KINDS: dict[str, tuple[tuple, str]] = {
    "angular_speed": (_D(time=-1), "rpm"),
    "angular_acceleration": (_D(time=-2), "rpm/s"),
    "angle": (_D(), "deg"),
    "dimensionless": (_D(), "-"),
    "length": (_D(length=1), "mm"),
    "area": (_D(length=2), "cm^2"),
    "volume": (_D(length=3), "cm^3"),
    "force": (_D(mass=1, length=1, time=-2), "N"),
    "torque": (_D(mass=1, length=2, time=-2), "N*m"),
    "power": (_D(mass=1, length=2, time=-3), "kW"),
    "pressure": (_D(mass=1, length=-1, time=-2), "bar"),
    "flow": (_D(length=3, time=-1), "L/min"),
    "velocity": (_D(length=1, time=-1), "mm/s"),
    "stiffness": (_D(mass=1, time=-2), "N/mm"),
    "density": (_D(mass=1, length=-3), "kg/m^3"),
    # F = c_f · ω² with ω in rad/s → c_f in N·s² (= kg·m)
    "centrifugal_coefficient": (_D(mass=1, length=1), "N*s^2"),
    "time": (_D(time=1), "s"),
    # control (issue 4).  Angular frequencies are rad/s inside; "Hz" means cycles/s.
    "frequency": (_D(time=-1), "Hz"),
    "level": (_D(), "dB"),                                        # 20 log10 |x|
    "shift_constant": (_D(mass=-1, length=-1, time=2), "1/(rad*N)"),  # σ_Ide, eq. 2.14
    "inner_gain": (_D(mass=-1, length=-1, time=2), "1/N"),        # C_h: command per N
    "speed_gain": (_D(mass=1, length=1, time=-1), "N/(rad/s)"),   # C_v: N per rad/s
    "force_rate": (_D(mass=1, length=1, time=-3), "N/s"),         # integrating valve gain
    # series CVT (issue 5)
    "rate": (_D(time=-1), "1/s"),                                 # ratio rate ṙ
    "damping": (_D(mass=1, time=-1), "N*s/m"),                     # Shafai b_s
    "compliance_rate": (_D(mass=-1, length=-1, time=1), "rad/s/N"),  # c_p of eq. 4.20
}

# kind → the magnitudes no CVT system can have, SI: |value| beyond ``PHYSICAL[kind]`` is a
# spec error whatever the field (a field may narrow it with its own bounds). They keep
# absurd numbers (1e308 mm, 1e9 Hz bounds, 10**400) from ever reaching a stage.
PHYSICAL: dict[str, float] = {
    "angular_speed": 1e5 * TWO_PI / 60,      # 100 000 rpm
    "angular_acceleration": 1e6 * TWO_PI / 60,   # 10⁶ rpm/s
    "angle": 2 * math.pi,
    "dimensionless": 1e6,
    "length": 10.0,                          # 10 m
    "area": 10.0,                            # 10 m²
    "volume": 1.0,                           # 1 m³ (per revolution)
    "force": 1e8,                            # 100 MN
    "torque": 1e7,                           # 10 MN·m
    "power": 1e8,                            # 100 MW
    "pressure": 1e9,                         # 10 000 bar
    "flow": 1.0,                             # 1 m³/s
    "velocity": 100.0,                       # 100 m/s
    "stiffness": 1e10,                       # 10⁷ N/mm
    "density": 3e4,                          # 30 000 kg/m³
    "centrifugal_coefficient": 1e3,
    "time": 1e7,                             # ~4 months
    "frequency": 1e7,                        # rad/s (1.6 MHz)
    "level": 400.0,                          # dB
    "shift_constant": 1e3,
    "inner_gain": 1e3,
    "speed_gain": 1e9,
    "force_rate": 1e12,
    "rate": 1e4,
    "damping": 1e12,
    "compliance_rate": 1e6,
}

# kind → the magnitude beyond which a value is unusual in CVT systems (SI): a warning, not an
# error (fields with a range of their own override it).
USUAL: dict[str, float] = {
    "angular_speed": 20000 * TWO_PI / 60, "angular_acceleration": 10000 * TWO_PI / 60,
    "angle": math.pi / 2, "dimensionless": 100.0, "length": 1.0, "area": 0.1, "volume": 1e-3,
    "force": 1e6, "torque": 5e4, "power": 2e6, "pressure": 300e5, "flow": 200 / 60e3,
    "velocity": 1.0, "stiffness": 1e7, "density": 2000.0, "centrifugal_coefficient": 10.0,
    "time": 1e5, "frequency": 1e5, "level": 200.0, "shift_constant": 1.0, "inner_gain": 1.0,
    "speed_gain": 1e6, "force_rate": 1e9, "rate": 100.0, "damping": 1e9, "compliance_rate": 1e3,
}

# Display units that are cycles, not radians: shown as x / 2π of the SI rad/s value.
_CYCLES = {"Hz": TWO_PI, "kHz": TWO_PI * 1e3}

# Display / spec unit → (factor to SI, dimension signature, carries an angle)
# Every entry is checked against pint in tests/test_units.py.
_FAST: dict[str, tuple[float, tuple, bool]] = {
    "rpm": (TWO_PI / 60.0, _D(time=-1), True),
    "rad/s": (1.0, _D(time=-1), True),
    "rps": (TWO_PI, _D(time=-1), True),
    "Hz": (1.0, _D(time=-1), False),
    "1/s": (1.0, _D(time=-1), False),
    "rpm/s": (TWO_PI / 60.0, _D(time=-2), True),
    "rad/s^2": (1.0, _D(time=-2), True),
    "deg": (math.pi / 180.0, _D(), True),
    "degree": (math.pi / 180.0, _D(), True),
    "rad": (1.0, _D(), True),
    "-": (1.0, _D(), False),
    "%": (0.01, _D(), False),
    "m": (1.0, _D(length=1), False),
    "cm": (0.01, _D(length=1), False),
    "mm": (1e-3, _D(length=1), False),
    "m^2": (1.0, _D(length=2), False),
    "cm^2": (1e-4, _D(length=2), False),
    "mm^2": (1e-6, _D(length=2), False),
    "cm^3": (1e-6, _D(length=3), False),
    "L": (1e-3, _D(length=3), False),
    "N": (1.0, _D(mass=1, length=1, time=-2), False),
    "kN": (1e3, _D(mass=1, length=1, time=-2), False),
    "N*m": (1.0, _D(mass=1, length=2, time=-2), False),
    "W": (1.0, _D(mass=1, length=2, time=-3), False),
    "kW": (1e3, _D(mass=1, length=2, time=-3), False),
    "J": (1.0, _D(mass=1, length=2, time=-2), False),
    "kJ": (1e3, _D(mass=1, length=2, time=-2), False),
    "Pa": (1.0, _D(mass=1, length=-1, time=-2), False),
    "kPa": (1e3, _D(mass=1, length=-1, time=-2), False),
    "MPa": (1e6, _D(mass=1, length=-1, time=-2), False),
    "bar": (1e5, _D(mass=1, length=-1, time=-2), False),
    "L/min": (1e-3 / 60.0, _D(length=3, time=-1), False),
    "m^3/s": (1.0, _D(length=3, time=-1), False),
    "m/s": (1.0, _D(length=1, time=-1), False),
    "mm/s": (1e-3, _D(length=1, time=-1), False),
    "N/m": (1.0, _D(mass=1, time=-2), False),
    "N/mm": (1e3, _D(mass=1, time=-2), False),
    "kg/m^3": (1.0, _D(mass=1, length=-3), False),
    "N*s^2": (1.0, _D(mass=1, length=1), False),
    "s": (1.0, _D(time=1), False),
    "ms": (1e-3, _D(time=1), False),
    "dB": (1.0, _D(), False),            # a level: the dB number itself (not in pint's sense)
    "1/(rad*N)": (1.0, _D(mass=-1, length=-1, time=2), True),
    "1/N": (1.0, _D(mass=-1, length=-1, time=2), False),
    "N/(rad/s)": (1.0, _D(mass=1, length=1, time=-1), True),
    "N/rpm": (60.0 / TWO_PI, _D(mass=1, length=1, time=-1), True),
    "N/s": (1.0, _D(mass=1, length=1, time=-3), False),
    "N*s/m": (1.0, _D(mass=1, time=-1), False),
    "rad/s/N": (1.0, _D(mass=-1, length=-1, time=1), True),
    "rad/s^2/N": (1.0, _D(mass=-1, length=-1), True),
    "rad/s^2/(N*m)": (1.0, _D(mass=-1, length=-2), True),
}
_NOT_PINT = {"dB": "a level is kept as its dB number; pint's dB is logarithmic"}

# JSON key suffix for display units that are not plain SI
_SUFFIX = {
    "rpm": "rpm", "rpm/s": "rpm_s", "deg": "deg", "mm": "mm", "cm^2": "cm2",
    "bar": "bar", "kW": "kw", "kN": "kn", "L/min": "l_min", "mm/s": "mm_s",
    "N/mm": "n_mm", "%": "pct", "cm^3": "cm3", "ms": "ms",
    "Hz": "hz", "dB": "db", "deg/s": "deg_s", "1/(rad*N)": "per_rad_n", "1/N": "per_n",
    "N/(rad/s)": "n_per_rad_s", "N/rpm": "n_per_rpm", "N/s": "n_s", "kJ": "kj",
}

_NUM_RE = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")

def unit_info(unit: str) -> tuple[float, tuple, bool]:
    """(factor to SI, dimension signature, carries an angle) of a unit string: the table of
    common spellings, else the unit grammar (unit_grammar.evaluate)."""
    u = unit.strip().replace("·", "*")
    if u in _FAST:
        return _FAST[u]
    from .unit_grammar import evaluate

    return evaluate(u)


def _article(words: str) -> str:
    """'an angular speed', 'a torque', 'a plain number' (the kind as the user reads it)."""
    words = "plain number" if words == "dimensionless" else words
    return ("an " if words[:1].lower() in "aeiou" else "a ") + words


def _describe(sig: tuple) -> str:
    if not sig:
        return "dimensionless"
    return " * ".join(f"{d}^{e}" if e != 1 else d for d, e in sig)


def parse_quantity(value, kind: str) -> float:
    """Read a spec value of ``kind`` into SI.

    ``value`` is a bare number (read in the kind's default unit, see KINDS) or a
    string "<number> <unit>".  Raises UnitError with a message for the user.
    """
    sig, default = KINDS[kind]
    if isinstance(value, bool):
        raise UnitError(f"expected a number or a quantity string, got {value!r}")
    if isinstance(value, (int, float)):
        try:
            number, unit = float(value), default
        except OverflowError:
            raise UnitError(f"a number of {len(str(value))} digits is not a number a spec can "
                            "mean") from None
    elif isinstance(value, str):
        m = _NUM_RE.match(value)
        if not m:
            raise UnitError(f"cannot read {value!r} as '<number> <unit>' (e.g. '3000 rpm')")
        if re.match(r"[eE][-+]?\d*$", m.group(2) or "") and not value[m.end(1):m.start(2)].strip() \
                and m.start(2) == m.end(1):
            raise UnitError(f"malformed number {value.strip()!r}: an exponent needs digits "
                            "(e.g. '3e5')")
        number = float(m.group(1))
        unit = m.group(2) or default
    else:
        raise UnitError(f"expected a number or a quantity string, got {type(value).__name__}")
    if not math.isfinite(number):
        raise UnitError("must be a finite number (NaN and infinity are not allowed)")
    if abs(number) > 1e300:
        raise UnitError(f"{number:g} is not a number a spec can mean")
    factor, usig, has_angle = unit_info(unit)
    if usig != sig:
        raise UnitError(
            f"unit {unit!r} has dimension {_describe(usig)}; {_article(kind.replace('_', ' '))} "
            f"needs {_describe(sig) if sig else 'no dimension'} (e.g. {default!r})"
        )
    if kind == "angle" and not has_angle:
        raise UnitError(f"unit {unit!r} is not an angle (use 'deg' or 'rad')")
    if kind == "dimensionless" and has_angle:
        raise UnitError(f"unit {unit!r} is an angle; this value is a plain number")
    if (unit.strip() == "dB") != (kind == "level"):
        raise UnitError(f"{_article(kind.replace('_', ' '))} is not a level in dB" if kind != "level"
                        else f"a level is given in dB (got {unit!r})")
    if kind in ("angular_speed", "angular_acceleration", "frequency") and not has_angle:
        # Hz, 1/s, 1/min: cycles per time on a shaft (see module docstring)
        factor *= TWO_PI
    return number * factor


@functools.lru_cache(maxsize=None)    # a few dozen display units, asked per number written
def si_factor(unit: str) -> float:
    """Factor that converts a value in ``unit`` to SI (angle-free speeds as in parse)."""
    if unit in _CYCLES:
        return _CYCLES[unit]
    factor, sig, has_angle = unit_info(unit)
    return factor


def to_unit(x, unit: str):
    """SI value(s) → value(s) in display ``unit`` (numpy arrays pass through)."""
    f = si_factor(unit)
    if isinstance(x, np.ndarray):
        return x / f
    return None if x is None else x / f


def num(x, unit: str, spec: str = "g") -> str:
    """SI value ``x`` as a number in display ``unit`` (format ``spec``), without the unit."""
    return format(float(to_unit(x, unit)), spec)


def fmt(x, unit: str, spec: str = "g") -> str:
    """SI value ``x`` as text in display ``unit`` with the unit: fmt(57.6, "rpm", ".0f") →
    '550 rpm'.  Messages and tables convert through here, never by hand."""
    shown = "" if unit == "-" else f" {pretty(unit)}"
    return num(x, unit, spec) + shown


def json_suffix(unit: str) -> str:
    """JSON key suffix of a display unit: '' for plain SI units (N, N*m, m, W, -)."""
    return _SUFFIX.get(unit, "")


def unit_of_json_key(key: str) -> str:
    """The display unit a JSON key's suffix names ('engine_speed_rpm' → 'rpm'): the inverse of
    json_suffix, the longest suffix first; '' for a key without one (plain SI)."""
    hits = [(len(s), u) for u, s in _SUFFIX.items() if key.endswith("_" + s)]
    return max(hits)[1] if hits else ""
