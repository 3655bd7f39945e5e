"""Named numerical defaults, in one place (issue 23): read by the spec rules and the stages,
and shown in the report's assumptions table.  Names are prefixed by the part of the tool
that reads them (``CONTROL_…``, ``SIM_…``), as python-control's ``config.defaults``.

Nothing here imports anything: a default is a number (or a tuple of numbers) in SI, with a
comment saying what it is and why it has this value.  ``ABOUT`` says, for the report's
defaults table, which spec section each built-in default serves (it is listed when the spec has that
section), the unit it is shown in and what it does.
"""

# --- control (stages/control, physics/control, spec rules of control:) ------------------------
#: PI integral times searched when ``control.<loop>.integral_times`` is empty: (first, last,
#: count), log-spaced, in units of 1/ω_b (ω_b: the band edge of the loop's sensitivity bound);
#: three decades below and one above the band cover a lag that barely acts to one that acts
#: inside the band.
CONTROL_INTEGRAL_TIMES = (1e-3, 10.0, 9)

#: The frequency grid starts this factor below the lowest band edge [-]: three decades below
#: every bound, where the loops' responses have reached their low-frequency asymptote.
CONTROL_GRID_BELOW_BAND = 1000.0

#: … and reaches at least this factor above every band edge [-] (a bound is judged in its
#: band; a decade beyond it shows the roll-off in the figures).
CONTROL_GRID_PAST_BAND = 10.0

#: Top of the coarse log grid [rad/s] on which the gain caps and the fine grid's top are found:
#: 1.6 MHz, far above any valve or shift dynamics.
CONTROL_COARSE_TOP = 1e7

#: Points of that coarse grid, from the fine grid's start to CONTROL_COARSE_TOP (~100 per decade
#: for the reference spec's 13 decades).
CONTROL_COARSE_POINTS = 1400

#: Gains are searched up to this factor above what the sensitivity bound needs at its band
#: edge [-] (60 dB: beyond it no bound-limited design lies) …
CONTROL_GAIN_HEADROOM = 1e3

#: … and up to this factor above the largest gain at the first two crossings of the negative
#: real axis of any model [-] (beyond those a delayed loop is unstable).
CONTROL_STABILITY_HEADROOM = 4.0

#: Largest turn of the delay's phase ωT between neighbouring frequencies [rad]: the Nyquist
#: count follows the curve only if it is continuous on the grid.
CONTROL_DELAY_STEP = 0.25

#: A gain searched has lost its loop where cap·|L0| falls below this [-]: no crossover above.
CONTROL_ROLL_OFF = 0.5

#: The fine grid runs this factor past the last frequency louder than CONTROL_ROLL_OFF [-].
CONTROL_GRID_TOP_MARGIN = 1.5

#: A measured valve FRF's lowest line is taken to lie on its low-frequency asymptote, and the
#: response's static sign read from it, when its phase is within this of 0° (positive) or of
#: ±180° (negative) [rad] (30°: a first-order lag below 0.58 of its corner).  Further off, the
#: data do not say how the Nyquist curve closes towards ω = 0 and no stability is certified.
CONTROL_FRF_LOW_PHASE = 3.141592653589793 / 6


#: name → (spec section it serves, unit of the value as shown, what it does) for the report
# --- the simulation (cvtsize/sim, stages/simulation) -----------------------------------------
#: [s] the time constant of the first-order filter through which the controller differences
#: the engine speed (simulation.acceleration_sensor): a speed derivative is noisy, and engine
#: and transmission controllers filter it over 5 … 50 ms; 20 ms, a value from that range
SIM_SENSOR_FILTER = 0.02
#: [s] the delay of the speed signal the controller reads: one 5 ms control task (or a CAN
#: frame at 200 Hz) between the sensor and the controller
SIM_SENSOR_DELAY = 0.005
#: [s] how long an envelope run holds each end of a ramp and each load: the speed loop's
#: transients (its crossover ~1 rad/s and above) settle within it
SIM_ENVELOPE_HOLD = 1.0
#: [rad/s²] the slow ramp across the served band (issue 20: ≤ 100 rpm/s must hold the
#: tolerance): 100 rpm/s, the control grid's middle acceleration (eq. 2.18)
SIM_ENVELOPE_SLOW = 100 * 2 * 3.141592653589793 / 60
#: a saturation is an error when lifting the limit would lower the largest deviation by at
#: least this fraction of the tolerance band, or raise the least safety factor by at least
#: this fraction of the margin s_f,req − 1 (issue 19 item 3: judged by its effect)
SIM_SATURATION_COST = 0.1

ABOUT = {
    "CONTROL_INTEGRAL_TIMES": ("control", "-", "PI integral times searched when the spec "
                               "lists none: first, last (× 1/ω_b, ω_b the loop's bound band "
                               "edge), count, log-spaced"),
    "CONTROL_GRID_BELOW_BAND": ("control", "-", "the frequency grid starts this factor below "
                                "the lowest band edge"),
    "CONTROL_GRID_PAST_BAND": ("control", "-", "the frequency grid reaches at least this factor "
                               "above every band edge"),
    "CONTROL_COARSE_TOP": ("control", "rad/s", "top of the coarse grid the gain caps and the "
                           "fine grid's top are found on"),
    "CONTROL_COARSE_POINTS": ("control", "-", "points of that coarse log grid"),
    "CONTROL_GAIN_HEADROOM": ("control", "-", "gains searched up to this factor above the "
                              "bound's need at its band edge"),
    "CONTROL_STABILITY_HEADROOM": ("control", "-", "… and above the largest gain at the first "
                                   "two negative-real-axis crossings"),
    "CONTROL_DELAY_STEP": ("control", "rad", "largest turn of the delay's phase between "
                           "neighbouring frequencies"),
    "CONTROL_ROLL_OFF": ("control", "-", "a searched gain has lost its loop where cap·|L0| is "
                         "below this"),
    "CONTROL_FRF_LOW_PHASE": ("control", "deg", "a measured FRF's lowest line gives the "
                              "static sign when its phase is this close to 0° or ±180°; "
                              "otherwise its stability is not certified"),
    "CONTROL_GRID_TOP_MARGIN": ("control", "-", "the grid runs this factor past the last "
                                "frequency louder than that"),
    "SIM_SATURATION_COST": ("simulation", "-", "a saturation is an error when lifting it would "
                            "gain this fraction of the tolerance band or of s_f,req − 1"),
}
