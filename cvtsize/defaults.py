"""Named numerical defaults, in one place (issue 23): read by the spec rules and the stages,
and shown in the report's assumptions table.  Names are prefixed by the part of the tool
that reads them (``CONTROL_…``, ``SIM_…``), as python-control's ``config.defaults``.

Nothing here imports anything: a default is a number (or a tuple of numbers) in SI, with a
comment saying what it is and why it has this value.
"""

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
