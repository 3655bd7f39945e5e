"""Units at the edges (cvtsize.units): the fast table agrees with pint; the Hz trap."""
import math

import pytest

from cvtsize import unit_grammar, units
from cvtsize.units import UnitError, parse_quantity

RPM = 2 * math.pi / 60


@pytest.mark.parametrize("unit", sorted(u for u in units._FAST if u != "-" and u not in units._NOT_PINT))
def test_fast_table_matches_pint(unit):
    """Every shortcut unit has pint's factor, dimension and angle flag (independent route)."""
    assert units._FAST[unit][0] == pytest.approx(unit_grammar.pint_unit(unit)[0], rel=1e-12)
    assert units._FAST[unit][1:] == unit_grammar.pint_unit(unit)[1:]


def test_the_two_entries_pint_cannot_judge():
    """'-' (a plain number) and 'dB' (kept as its dB number; pint's dB is logarithmic)."""
    assert units._FAST["-"] == (1.0, (), False)
    assert unit_grammar.pint_unit("dimensionless")[0] == 1.0 and unit_grammar.pint_unit("dimensionless")[1] == ()
    assert parse_quantity(0.05, "dimensionless") == 0.05 and parse_quantity("5 %", "dimensionless") == 0.05
    assert units._FAST["dB"] == (1.0, (), False) and "dB" in units._NOT_PINT
    assert parse_quantity("-30 dB", "level") == -30 and parse_quantity(-30, "level") == -30
    assert units.to_unit(-26.0, "dB") == -26.0
    import pint   # here: pint (and the dask it probes) cost a worker's collection ~0.2 s

    ureg = pint.UnitRegistry()
    assert ureg.Quantity(-30, "dB").to("dimensionless").magnitude == pytest.approx(1e-3)   # pint's: a ratio


def test_bare_numbers_use_the_documented_unit():
    assert parse_quantity(3000, "angular_speed") == pytest.approx(3000 * RPM)
    assert parse_quantity(40, "pressure") == pytest.approx(40e5)
    assert parse_quantity(11, "angle") == pytest.approx(math.radians(11))
    assert parse_quantity(140, "length") == pytest.approx(0.140)


def test_strings_are_converted():
    assert parse_quantity("3000 rpm", "angular_speed") == pytest.approx(314.159265, rel=1e-8)
    assert parse_quantity("4 MPa", "pressure") == pytest.approx(40e5)
    assert parse_quantity("120 N*m", "torque") == 120
    assert parse_quantity("120 N·m", "torque") == 120
    assert parse_quantity("5 %", "dimensionless") == pytest.approx(0.05)
    assert parse_quantity("0.2 rad", "angle") == pytest.approx(0.2)
    # through pint (not in the fast table)
    assert parse_quantity("1.5 inch", "length") == pytest.approx(0.0381)
    assert parse_quantity("0.04 hp", "power") == pytest.approx(0.04 * 745.69987, rel=1e-6)


def test_hz_on_a_shaft_means_revolutions_per_second():
    """pint reads 50 Hz as 50 rad/s; a 50 Hz shaft turns at 3000 rpm (units docstring)."""
    import pint   # here: pint (and the dask it probes) cost a worker's collection ~0.2 s

    ureg = pint.UnitRegistry()
    assert ureg.Quantity("50 Hz").to("rad/s").magnitude == pytest.approx(50)   # the trap
    assert parse_quantity("50 Hz", "angular_speed") == pytest.approx(3000 * RPM)
    assert parse_quantity("50 1/s", "angular_speed") == pytest.approx(3000 * RPM)
    assert parse_quantity("20 Hz/s", "angular_acceleration") == pytest.approx(1200 * RPM)
    assert parse_quantity("314.159 rad/s", "angular_speed") == pytest.approx(314.159)


@pytest.mark.parametrize("value,kind", [
    ("40 rpm", "pressure"), ("11 mm", "angle"), ("5 %", "angle"), ("11 deg", "dimensionless"),
    ("120 Nm", "torque"), ("3000 furlongs", "angular_speed"), ("fast", "length"), (True, "length"),
    ("nan mm", "length"), (float("inf"), "length"),
])
def test_wrong_dimension_or_garbage_is_refused(value, kind):
    with pytest.raises(UnitError):
        parse_quantity(value, kind)


def test_levels_and_cycle_frequencies():
    """dB only for levels; Hz is cycles/s for a frequency (10 Hz = 2π·10 rad/s), as for shafts."""
    assert parse_quantity("-30 dB", "level") == -30
    assert parse_quantity("10 Hz", "frequency") == pytest.approx(2 * math.pi * 10)
    assert parse_quantity("10 rad/s", "frequency") == pytest.approx(10)
    assert units.to_unit(2 * math.pi * 10, "Hz") == pytest.approx(10)
    with pytest.raises(units.UnitError):
        parse_quantity("5 dB", "dimensionless")
    with pytest.raises(units.UnitError):
        parse_quantity("-30 %", "level")
    # gain units: N per rpm is not N per rad/s (eq. 2.38's gains carry no unit in the text)
    assert parse_quantity("80 N/rpm", "speed_gain") == pytest.approx(80 * 60 / (2 * math.pi))
    assert parse_quantity("80 N*s/rad", "speed_gain") == pytest.approx(80)
