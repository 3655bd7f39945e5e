"""The unit expressions a spec may write, read by a small grammar that cannot crash.

    unit    := "-" | "dB" | product
    product := power (("*" | "·" | "/") power)*
    power   := primary ("^" integer)?
    primary := atom | "(" product ")" | "1"            ("1" only as in "1/s")
    atom    := a known unit name, with an SI prefix where the unit takes one (kN, MPa, mm)

Two units side by side without an operator ("rpm dB", "% %", "N/mm deg") are an error, and
so is a number inside the expression ("m/0"), an unbalanced parenthesis, an exponent
without digits, or an unknown name — each with a message, and for a name the spelling it
probably means (case-insensitive: "KW" → kW, "Mpa" → MPa; "Nm" → N*m). Names outside the
table are looked up in pint (lazily) only as a whole atom.

Functions
---------
evaluate(text) → (factor to SI, dimension signature, carries an angle); raises UnitError
pint_unit(name) → the same through pint (lazily imported; its registry made once)
pretty(unit)    → the unit as tables print it (N*m → N·m), without numpy (cvtsize.units too)
"""
from __future__ import annotations

import difflib
import math
import re

TWO_PI = 2.0 * math.pi


class UnitError(ValueError):
    """A spec value whose unit is unknown, malformed or of the wrong dimension."""


def _D(**k):
    return tuple(sorted((f"[{n}]", e) for n, e in k.items() if e))


# atom → (factor to SI, dimension exponents, carries an angle, takes SI prefixes)
_ATOMS = {
    "m": (1.0, _D(length=1), False, True), "g": (1e-3, _D(mass=1), False, True),
    "s": (1.0, _D(time=1), False, True), "N": (1.0, _D(mass=1, length=1, time=-2), False, True),
    "W": (1.0, _D(mass=1, length=2, time=-3), False, True),
    "J": (1.0, _D(mass=1, length=2, time=-2), False, True),
    "Pa": (1.0, _D(mass=1, length=-1, time=-2), False, True),
    "L": (1e-3, _D(length=3), False, True), "l": (1e-3, _D(length=3), False, True),
    "Hz": (1.0, _D(time=-1), False, True), "bar": (1e5, _D(mass=1, length=-1, time=-2), False, True),
    "rad": (1.0, _D(), True, True),
    "rpm": (TWO_PI / 60.0, _D(time=-1), True, False), "rps": (TWO_PI, _D(time=-1), True, False),
    "deg": (math.pi / 180.0, _D(), True, False), "degree": (math.pi / 180.0, _D(), True, False),
    "°": (math.pi / 180.0, _D(), True, False), "min": (60.0, _D(time=1), False, False),
    "h": (3600.0, _D(time=1), False, False), "%": (0.01, _D(), False, False),
    "t": (1e3, _D(mass=1), False, False),
}
_PREFIX = {"G": 1e9, "M": 1e6, "k": 1e3, "c": 1e-2, "m": 1e-3, "µ": 1e-6, "u": 1e-6, "n": 1e-9}
_HINTS = {"nm": "N*m", "knm": "kN*m", "nmm": "N*mm", "lpm": "L/min", "l/min": "L/min",
          "deg/sec": "deg/s", "sec": "s", "secs": "s", "hr": "h", "degc": "(not a unit cvtsize "
          "takes: temperatures are not spec values)", "kgf": "N (1 kgf = 9.81 N)"}

_TOKEN = re.compile(r"\s*(?:(?P<name>[A-Za-zµΩ°%][A-Za-z0-9µΩ°_]*)|(?P<int>[-+]?\d+(?:\.\d*)?)"
                    r"|(?P<op>[*·/^()]))")


def _atom(name: str):
    if name in _ATOMS:
        f, d, a, _ = _ATOMS[name]
        return f, d, a
    for p, pf in _PREFIX.items():
        base = name[len(p):]
        if name.startswith(p) and base in _ATOMS and _ATOMS[base][3]:
            f, d, a, _ = _ATOMS[base]
            return f * pf, d, a
    return _pint_atom(name)


def _known_names():
    names = set(_ATOMS)
    for p in ("k", "M", "G", "m", "c"):
        names |= {p + b for b, v in _ATOMS.items() if v[3]}
    return sorted(names)


def suggest(name: str) -> str:
    """The spelling ``name`` probably means ('' when there is no close one)."""
    low = name.lower()
    if low in _HINTS:
        return _HINTS[low]
    names = _known_names()
    same = [n for n in names if n.lower() == low]
    if same:
        return same[0]
    close = difflib.get_close_matches(name, names, n=1, cutoff=0.75)
    return close[0] if close else ""


def _pint_atom(name: str):
    """A unit name outside the table that pint knows exactly as written (psi, inch, lbf, hp);
    one-letter names are not looked up (pint's 'e', 'c', 'G' are constants, not units)."""
    hint = suggest(name)
    more = f" (did you mean {hint!r}?)" if hint else ""
    if len(name) < 2 or name.lower() in _HINTS or (hint and hint.lower() == name.lower()):
        raise UnitError(f"unknown unit {name!r}{more}")
    try:
        factor, sig, has_angle = pint_unit(name)
    except UnitError:
        raise UnitError(f"unknown unit {name!r}{more}") from None
    if not math.isfinite(factor) or factor == 0:
        raise UnitError(f"unit {name!r} has no usable size")
    return factor, sig, has_angle


def _tokens(text: str):
    pos, out = 0, []
    while pos < len(text):
        if text[pos:].strip() == "":
            break
        m = _TOKEN.match(text, pos)
        if not m or m.end() == pos:
            raise UnitError(f"cannot read the unit {text!r} at {text[pos:].strip()[:10]!r}")
        kind = m.lastgroup
        out.append((kind, m.group(kind), m.start(kind)))
        pos = m.end()
    return out


class _Parser:
    def __init__(self, text):
        self.text, self.toks, self.i = text, _tokens(text), 0

    def peek(self):
        return self.toks[self.i] if self.i < len(self.toks) else (None, None, len(self.text))

    def take(self):
        t = self.peek()
        self.i += 1
        return t

    def product(self):
        f, d, a = self.power()
        while True:
            kind, val, _ = self.peek()
            if kind == "op" and val in "*·/":
                self.take()
                g, e, b = self.power()
                f, d, a = (f * g, _mul(d, e, 1), a or b) if val != "/" else \
                    (f / g, _mul(d, e, -1), a or b)
            elif kind in ("name", "int") or (kind == "op" and val == "("):
                raise UnitError(f"two units side by side in {self.text!r}: join them with "
                                "'*' or '/' (e.g. 'N*m'), and give one unit per value")
            else:
                return f, d, a

    def power(self):
        f, d, a = self.primary()
        kind, val, _ = self.peek()
        if kind == "op" and val == "^":
            self.take()
            k2, v2, _ = self.take()
            if k2 != "int" or not re.fullmatch(r"[-+]?\d+", v2 or ""):
                raise UnitError(f"an exponent needs a whole number in {self.text!r} (e.g. 'm^2')")
            n = int(v2)
            if abs(n) > 4:
                raise UnitError(f"exponent {n} in {self.text!r}: no spec unit needs more than 4")
            f, d = f ** n, tuple((k, e * n) for k, e in d)
        return f, d, a

    def primary(self):
        kind, val, _ = self.take()
        if kind == "name":
            if val == "dB":
                raise UnitError("dB is a level on its own, not part of a unit expression")
            return _atom(val)
        if kind == "op" and val == "(":
            r = self.product()
            k2, v2, _ = self.take()
            if k2 != "op" or v2 != ")":
                raise UnitError(f"unbalanced parentheses in {self.text!r}")
            return r
        if kind == "int" and val == "1" and self.peek()[1] == "/":
            return 1.0, (), False
        if kind is None:
            raise UnitError(f"the unit {self.text!r} ends where a unit name is expected")
        if kind == "int":
            raise UnitError(f"a number inside the unit {self.text!r}: only '1' as in '1/s', "
                            "and whole exponents after '^'")
        raise UnitError(f"unexpected {val!r} in the unit {self.text!r}")


def _mul(d, e, sign):
    out = dict(d)
    for k, v in e:
        out[k] = out.get(k, 0) + sign * v
    return tuple(sorted((k, v) for k, v in out.items() if v))


def evaluate(text: str):
    """(factor to SI, dimension signature, carries an angle) of a unit expression."""
    t = text.strip()
    if t in ("-", ""):
        return 1.0, (), False
    if t == "dB":
        return 1.0, (), False
    if len(t) > 64:
        raise UnitError(f"a unit of {len(t)} characters: no spec unit is that long")
    p = _Parser(t)
    f, d, a = p.product()
    if p.i < len(p.toks):
        kind, val, _ = p.peek()
        raise UnitError(f"unbalanced parentheses in {t!r}" if val == ")" else
                        f"unexpected {val!r} in the unit {t!r}")
    if not math.isfinite(f) or f == 0:
        raise UnitError(f"the unit {t!r} has no usable size")
    return f, d, a


_UREG = None


def pint_registry():
    """The pint registry, created on first use (its import costs ~0.3 s)."""
    global _UREG
    if _UREG is None:
        import pint

        _UREG = pint.UnitRegistry(cache_folder=":auto:")
    return _UREG


def pint_unit(unit: str) -> tuple[float, tuple, bool]:
    """(factor to SI, dimension signature, carries an angle) of a unit via pint; UnitError for
    whatever pint cannot read."""
    ureg = pint_registry()
    try:
        q = ureg.Quantity(1.0, unit)
        root = q.to_root_units()
    except Exception as exc:   # noqa: BLE001 - whatever pint raises, it is not a unit here
        raise UnitError(f"unknown unit {unit!r} ({exc})") from None
    dims = dict(q.dimensionality)
    # the root of pint's default registry is gram; SI is kilogram
    factor = float(root.magnitude) * 1e-3 ** dims.get("[mass]", 0)
    has_angle = "radian" in {str(u) for u in root.units._units}
    return factor, tuple(sorted((k, int(v)) for k, v in dims.items() if v)), has_angle


def pretty(unit: str) -> str:
    """Unit as printed in tables (N*m → N·m, cm^2 → cm², '-' stays '-')."""
    return unit.replace("*", "·").replace("^2", "²").replace("^3", "³")
