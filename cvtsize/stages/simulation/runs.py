"""The simulation stage's runs (stages/simulation/__init__.py): the cycle the spec names, the
cycle-independent Setup, the verdict's plan (the drive cycle, the envelope set on every plant),
the batch on every core, and each saturation run again without its limit."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ...machine import cores
from ...records import dataclass
from ...units import fmt
from ..control import speed_loop
from . import Needs
from . import checks as checks_
from . import corners as corners_
from . import envelope
from .result import build, summary

#: time-series spacing of the envelope runs [s] (the figure's; metrics use every step)
ENVELOPE_INTERVAL = 0.005
#: … of the corners' runs (drawn only when one decides a check)
CORNER_INTERVAL = 0.02
#: counterfactual runs per saturation kind: the runs where the limit acted longest
LIFTED_RUNS = 3
#: the envelope runs every uncertainty corner runs: the band runs and the load steps; the
#: slow ramp (a steady test of the band, 84 s: a third of the corners' cost) runs on the
#: nominal plant
CORNER_KINDS = ("band", "steps")


def load_cycle(sim, engine, base: Path):
    """The cycle the section names: the bundled WHTC, denormalized with the spec's engine
    speeds (UN GTR No. 4), or a CSV relative to the spec.  Raises SpecErrors for a bad file."""
    from ...spec.cycle import Cycle, read_cycle, whtc, whtc_engine_speed

    if sim.cycle == "whtc":
        t, norm = whtc()
        w = sim.whtc
        n = whtc_engine_speed(norm, engine.speeds.idle, w.low_speed, w.preferred_speed,
                              w.high_speed)
        return Cycle("WHTC (UN GTR No. 4), denormalized with idle "
                     f"{fmt(engine.speeds.idle, 'rpm', '.0f')}, n_lo {fmt(w.low_speed, 'rpm', '.0f')}, "
                     f"n_pref {fmt(w.preferred_speed, 'rpm', '.0f')}, n_hi {fmt(w.high_speed, 'rpm', '.0f')}",
                     t, n)
    path = Path(sim.cycle)
    return read_cycle(path if path.is_absolute() else base / path)


def prepare(spec, needs: Needs, preload: bool = False):
    """The cycle-independent part of a run (sim.run.Setup): models, tables, controllers.  One
    Setup runs any number of cycles (the batch benchmark, the tests' own cycles).  With
    ``preload``, numba and the model's kernel load on a thread meanwhile (returned, to join)."""
    import threading

    from ...sim import run as sim_run

    loop, _, kmodel = speed_loop(spec, needs.kinematics, needs.geometry.solved)
    loader = None
    if preload:
        k = len(loop.model.constants(np.array([1.0])))
        loader = threading.Thread(target=sim_run.preload, daemon=True,
                                  args=(loop.model.time_domain, loop.model.name, k))
        loader.start()
    s = sim_run.setup(spec, needs, loop, kmodel)
    return (s, loader) if preload else s


def _bounded_run(sim, setup, cycle):
    """The run must have at least two steps and at most MAX_SIM_STEPS (the spec's own step is
    checked on reading; the automatic one, from the loops' dynamics, only here)."""
    from ...sim.build import span
    from ...spec.consistency import MAX_SIM_STEPS
    from ...spec.errors import SpecProblem

    t0, t1 = span(cycle, sim.start, sim.duration)
    if t1 - t0 < 2 * setup.step:
        raise SpecProblem(("simulation", "start"), (
            f"starts at {sim.start:g} s into a cycle of {cycle.time[-1] - cycle.time[0]:g} s: "
            "nothing left to simulate"))
    n = (t1 - t0) / setup.step
    if n > MAX_SIM_STEPS:
        where = ("simulation", "step") if sim.step is not None else ("simulation",)
        raise SpecProblem(where, (
            f"{t1 - t0:g} s at a step of {setup.step:.3g} s is {n:.3g} steps (limit "
            f"{MAX_SIM_STEPS:g}): a longer step or a shorter duration"))


@dataclass(frozen=True)
class Planned:
    """A run of the verdict: its name and kind, its plant, the batch job."""
    name: str
    kind: str
    corner: object            # corners.Corner
    job: object               # sim.run.Job


def plan(spec, needs: Needs, setup, cycle, which=("cycle", "envelope")) -> list[Planned]:
    """The verdict's runs: the cycle on the nominal plant, the envelope set on every plant of
    the uncertainty set (``which`` may leave out a part: the tests' variants); each with its
    per-step inputs built (the drive cycle's, millions of steps, take ~0.1 s: built here, while
    numba loads on its thread, not by the batch's thread just before its longest run; they
    are held until the verdict returns, ~90 MB for the WHTC's 2.7 million steps)."""
    from ...sim.build import cycle_inputs
    from ...sim.run import Job

    sim = spec.simulation
    plants = corners_.corners(spec, setup)
    out = []
    if "cycle" in which:
        inputs = cycle_inputs(cycle, setup.step, sim.start, sim.duration, setup.load_power)
        out.append(Planned("drive cycle", "cycle", plants[0], Job(
            setup, cycle, sim.start, sim.duration, sim.output_interval, inputs)))
    if "envelope" in which:
        env = envelope.runs(spec, needs.clamping, setup)
        inputs = [cycle_inputs(r.cycle, setup.step, 0.0, None, setup.load_power) for r in env]
        for c in plants:
            nominal = c.label == corners_.NOMINAL
            every = ENVELOPE_INTERVAL if nominal else CORNER_INTERVAL
            out += [Planned(r.name, r.kind, c, Job(c.setup, r.cycle, 0.0, None, every, x))
                    for r, x in zip(env, inputs) if nominal or r.kind in CORNER_KINDS]
    return out


def _slip_scale(corner) -> float:
    return corner.setup.params.variator.slip_scale


def _effects(planned, summaries) -> dict:
    """Each saturation that happened, run again without its limit (corners.lifted) where it
    acted longest: kind → checks.Effect, the run where it cost most."""
    from ...sim.run import batch

    jobs, keys = [], []
    for kind, (field_, _, _) in checks_.SATURATIONS.items():
        hit = sorted((i for i, s in enumerate(summaries) if getattr(s, field_) > 0),
                     key=lambda i: -getattr(summaries[i], field_))[:LIFTED_RUNS]
        for i in hit:
            j = planned[i].job
            free = corners_.lifted(j.setup, kind)
            jobs.append(type(j)(free, j.cycle, j.start, j.duration, 1.0, j.inputs))
            keys.append((kind, i))
    out = {}
    for (kind, i), o in zip(keys, batch(jobs, cores())):
        p = planned[i]
        free = summary(p.name, p.kind, p.corner.label, o, _slip_scale(p.corner))
        dev, sf = checks_.cost(summaries[i], free)
        e = checks_.Effect(summaries[i], dev, sf)
        best = out.get(kind)
        if best is None or max(dev, sf) > max(best.deviation, best.safety):
            out[kind] = e
    return out


def verdict(loaded, needs: Needs, which=("cycle", "envelope")):
    """The verdict's runs through the kernel: (SimulationResult, effects) for ``run`` to check
    (``which`` as in ``plan``)."""
    from ...sim.run import batch

    spec = loaded.spec
    cycle = load_cycle(spec.simulation, spec.engine, Path(loaded.path).parent)
    setup, loader = prepare(spec, needs, preload=True)
    _bounded_run(spec.simulation, setup, cycle)
    planned = plan(spec, needs, setup, cycle, which)
    loader.join()
    outcomes = batch([p.job for p in planned], cores())
    summaries = [summary(p.name, p.kind, p.corner.label, o, _slip_scale(p.corner))
                 for p, o in zip(planned, outcomes)]
    effects = _effects(planned, summaries)
    return build(spec, setup, cycle, (planned, outcomes, summaries), needs), effects


