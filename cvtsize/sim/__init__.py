"""The drive-cycle simulation of the CS-PTO (stage ``simulation``; docs/models.md §11).

Modules
-------
kernel   the compiled time-stepping loop (numba; imported only when a simulation runs)
build    the kernel's inputs from the stages' own models: tables, valve state space, cycle
run      setup(...) once per design, run(setup, cycle) per cycle
"""
