"""Loop analysis on frequency responses: exact delays, Nyquist counts, gain sets and gain
design (eq. 2.28, 2.33–2.38), by topic:

frequency   grids refined for a delay, rational models, the exact delay, the speed loop's
            magnitudes, the controller's c(jω)
nyquist     real-axis crossings, stable gain sets, closed-loop RHP poles, margins
gainsets    unions of intervals; the gains a bound or a margin forbids
design      one loop's gain design over every model (LoopProblem → GainDesign)

Angular frequencies ω [rad/s]; a loop L(jω) = K · L0(jω) with the controller gain K > 0
factored out (P: L0 = G; PI: L0 = G (1 + 1/(T_i jω))).  Every array of responses has
shape (models, frequencies).  Gain sets are unions of disjoint open intervals, as an (n, 2)
array of [lo, hi].  Everything is importable from here (``from cvtsize.physics import
control as ctl``).
"""
from __future__ import annotations

from ...defaults import CONTROL_GAIN_HEADROOM as GAIN_HEADROOM
from ...defaults import CONTROL_STABILITY_HEADROOM as STABILITY_HEADROOM
from .design import (Bound, GainDesign, LoopProblem, admissible, best_compromise, bound_margins,
                     design_gain, grid_top, recommend, search_cap)
from .frequency import (controller, delay, frequency_grid, grid_size, grid_start, past_band,
                        rational, speed_loop_magnitudes, worst_in_band)
from .gainsets import (bound_forbidden, complement, intersect, margin_forbidden, merge,
                       widest)
from .nyquist import (crossings, gain_margins_at, gain_segments, margins, merged_by_model,
                      stable_gain_set, unstable_poles)

__all__ = ["GAIN_HEADROOM", "STABILITY_HEADROOM", "Bound", "GainDesign", "LoopProblem",
           "admissible", "best_compromise", "bound_margins", "design_gain", "grid_top",
           "recommend", "search_cap", "controller", "delay", "frequency_grid", "grid_size",
           "grid_start", "past_band",
           "rational", "speed_loop_magnitudes", "worst_in_band", "bound_forbidden", "complement",
           "intersect", "margin_forbidden", "merge", "widest", "crossings", "gain_margins_at",
           "gain_segments", "margins", "merged_by_model", "stable_gain_set", "unstable_poles"]
