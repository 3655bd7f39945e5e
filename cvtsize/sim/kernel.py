"""The time-stepping kernel of the CS-PTO simulation: one compiled loop per shift model (numba,
imported only by the kernel's modules, only when a simulation runs).

``compiled(form)`` is the kernel of a shift model's time-domain form (a TimeDomain: the
model's own ``rate`` and ``gain`` functions, models/shift/_base.py) — the loop below with the
form's functions closed over and everything else from sim/steps.py and sim/finish.py (their
parts inlined, their leaves compiled once for every model: sim/lookup.py).  Nothing here knows
a model: any registered model with a time-domain form runs.  One kernel per form and process
(``functools.cache``) and one per form on disk (numba's cache, next to this module; the key
carries a fingerprint of the sources compiled in, so an edited model or step recompiles).

``run(kernel, model_name, args)`` calls a kernel; when numba compiles it (a cold cache: a
fresh installation) it says so on stderr first, once, and one process at a time compiles a
model's kernel (the others wait and load it from the cache).

The kernel: ``simulate(params, inputs, plant, ctrl, out)`` (sim/records.py: the packed Params,
Inputs, Plant, Controller, Out) runs the whole cycle, one fixed step per entry of the inputs,
and fills ``out``: the time series every ``p.run.every`` steps, the metrics of every step, the
loop's state at the end. Per step (docs/models.md §11): the operating point, the controller's
ω_e and ω̇_e (its sensor), the arrangement, A.1's σ forces with the feedforward's shift force
ṙ_d/G (G the controller's ``gain``), the speed and pressure loops, the plant's ṙ =
plant_scale · ``rate`` (outside the model's validity with its fallback's constants, flagged),
the limits, the metrics, the ratio's step.
"""
from __future__ import annotations

import contextlib
import functools
import hashlib
import inspect
import marshal
import os
import sys

import numba
import numpy as np
from numba.core import event
from numba.extending import register_jitable

from . import finish, lookup, records, steps
from .records import State

#: a cold compilation of a model's kernel on the 2-core development machine [s]: ~18 s CPU for
#: the first (the shared steps compile with it), ~11 s for a further model (tests/benchmarks/
#: simulation.py --compile measures both); the stderr note quotes it
COMPILE_SECONDS = 20

_JITABLE: set = set()


def _no_gain(c, s):
    """A model without the form ṙ = G (F_p − κ F_s): no shift force fed forward (G = 0)."""
    return 0.0


def _jitable(fn):
    """``fn`` callable from compiled code (numba.extending.register_jitable, once per function)."""
    if fn not in _JITABLE:
        register_jitable(fn)
        _JITABLE.add(fn)
    return fn


def _source(obj) -> bytes:
    """The source text of a module or function; without a source file, its compiled code."""
    try:
        return inspect.getsource(obj).encode()
    except (OSError, TypeError):
        code = getattr(obj, "__code__", None)
        return marshal.dumps(code) if code is not None else repr(obj).encode()


def fingerprint(form) -> str:
    """A hash of what a form's kernel compiles: the modules of its rate and gain, and the
    kernel's own steps and records."""
    h = hashlib.sha256()
    for fn in (form.rate, form.gain or _no_gain):
        h.update(_source(sys.modules.get(fn.__module__, fn)))
    for mod in (lookup, steps, finish, records, sys.modules[__name__]):
        h.update(_source(mod))
    return h.hexdigest()[:16]


@functools.cache
def compiled(form):
    """The kernel of one time-domain form (compiled on its first call, or loaded from the cache)."""
    kernel = _kernel(_jitable(form.rate), _jitable(form.gain or _no_gain), fingerprint(form))
    _lean_loads(kernel)
    return kernel


def _lean_loads(kernel) -> None:
    """Load ``kernel`` from numba's cache without refreshing numba's target context first.

    numba's ``FunctionCache.load_overload`` refreshes the whole context before it looks in the
    cache: it imports and registers every lowering numba has (~0.16 s of CPU holding the GIL,
    three quarters of a cached kernel's load, on the verdict's critical path).  Only a
    compilation needs them; a cached kernel is machine code that needs numba's runtime (NRT),
    its helpers, the C library and Python's C API, all there without the refresh.  So a hit is
    loaded after initialising the runtime only, and handed out once every function its code
    calls outside itself has an address (``_unresolved``: a call of one without would crash,
    not raise).  A miss, an unresolved call, or a lean load that raises goes to numba's own
    load (the refresh, then the load — a second copy of the code, the first one left unused —
    or the compilation).  Where numba lacks the internals used here (a release that moved
    them), numba's own load stays."""
    cache = getattr(kernel, "_cache", None)
    own = getattr(cache, "_load_overload", None)
    guard = getattr(cache, "_guard_against_spurious_io_errors", None)
    try:
        from numba.core.runtime import nrt
    except ImportError:         # pragma: no cover - another numba release
        return
    if own is None or guard is None:
        return
    full = cache.load_overload

    def load_overload(sig, target_context):
        try:
            nrt.rtsys.initialize(target_context)
            with guard():
                cres = own(sig, target_context)
                if cres is not None and not _unresolved(cres.library):
                    return cres
        except Exception:       # noqa: BLE001 - numba's own load decides, and raises
            pass                # what is really wrong
        return full(sig, target_context)

    cache.load_overload = load_overload


def _unresolved(library) -> list:
    """The functions a loaded library's code declares (calls outside itself) that have no
    address: neither defined in numba's session of the JIT engine nor a symbol of the process
    (numba's runtime and helpers registered with LLVM, the C library, Python's C API).  LLVM's
    own intrinsics are not looked up.  A library whose declarations cannot be read (another
    numba release) counts as unresolved."""
    import llvmlite.binding as ll

    module = getattr(library, "_shared_module", None)
    engine = getattr(getattr(library, "_codegen", None), "_engine", None)
    if module is None or not hasattr(engine, "is_symbol_defined"):
        return ["(declarations not readable)"]
    return [f.name for f in module.functions if f.is_declaration
            and not f.name.startswith("llvm.") and not engine.is_symbol_defined(f.name)
            and not ll.address_of_symbol(f.name)]


def _kernel(rate, gain, stamp):
    """The loop with the model's ``rate`` and ``gain`` compiled in (closed over: numba hashes
    the closure — the functions by name and ``stamp`` — into the cache key)."""

    @numba.njit(**lookup.OPTS)
    def simulate(params, inputs, plant, ctrl, out):
        stamp  # noqa: B018 - the sources' fingerprint: part of numba's cache key
        p, z, m, nan = params[0], out.state[0], out.metrics[0], np.nan
        steps.begin(p, z, m)
        plant, ctrl = lookup.uncounted(plant, ctrl)
        series, ring, x, c_p, c_c = lookup.uncounted_work(out)
        live, nr = p.strategy.feedforward, p.grid.n_r
        for n in range(inputs.w_e.shape[0]):
            pt = steps.point(p, plant.geo, inputs.w_e[n], inputs.dw_e[n], inputs.P_load[n], z.r)
            w_m, dw_m = steps.sense(p, z, inputs.w_e, inputs.dw_e, n)
            new, dd = steps.switch(p, z, dw_m, n) or live, 0.0
            if live:     # A.1's shift force from the controller's model
                lookup.constants(ctrl.coeff, pt.u, nr, c_c)
                G = gain(c_c, State(z.r, pt.w_p, pt.w_s, nan, nan, nan, pt.dxp, nan))
                dd = steps.shift_force(w_m, dw_m, z.r, G)
            f = steps.actuate(p, z, (ctrl, plant.valve), (ring, x), pt, (new, dd))
            k, kok, kin = steps.plant_kappa(p, plant.kappa, plant.kappa_ok, plant.kappa_in, pt,
                                            f.F_s)
            lookup.constants(plant.coeff, pt.u, nr, c_p)
            rdot = p.run.plant_scale * rate(c_p, State(z.r, pt.w_p, pt.w_s, f.F_p, f.F_s, k,
                                                       pt.dxp, nan))
            outside = steps.outside_model(plant.bad, pt, nr)   # the fallback's constants there
            finish.finish(p, z, m, series, pt, (f, n, (rdot, outside, kok, kin)))
        m.n_steps = inputs.w_e.shape[0]

    return simulate


class _Announce(event.Listener):
    """Says on stderr, once, that a kernel is being compiled (numba's "numba:compile" event
    fires for a compilation, not for a load from the cache)."""

    def __init__(self, kernel, name):
        self.kernel, self.name, self.said = kernel, name, False

    def on_start(self, ev):
        if ev.data["dispatcher"] is self.kernel and not self.said:
            self.said = True
            print(f"cvtsize: compiling the simulation kernel for shift model {self.name!r} once "
                  f"(~{COMPILE_SECONDS} s); later runs load it from the cache", file=sys.stderr,
                  flush=True)

    def on_end(self, ev):
        pass


@contextlib.contextmanager
def _compiling(kernel, model_name: str):
    """One process at a time compiles a model's kernel: an exclusive lock on a file in the
    temporary folder, named after the model and the installation (``check -j 2`` on a cold
    cache, or two test workers, would otherwise compile the same kernel twice, ~15 s of CPU
    each). A process that waited finds the kernel in numba's cache and loads it.  Where the
    platform has no ``fcntl`` (Windows), nothing is locked."""
    try:
        import fcntl
    except ImportError:       # pragma: no cover - not POSIX
        yield
        return
    import tempfile

    key = hashlib.sha256(f"{kernel.py_func.__code__.co_filename}:{model_name}".encode())
    path = os.path.join(tempfile.gettempdir(), f"cvtsize-kernel-{key.hexdigest()[:16]}.lock")
    try:
        lock = open(path, "a")
    except OSError:           # another user's lock file, a read-only temp: compile unlocked
        yield
        return
    with lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def run(kernel, model_name: str, args: tuple) -> None:
    """kernel(*args); the first call in a process may compile it (one process at a time,
    ``_compiling``), and then says so."""
    if kernel.signatures:
        kernel(*args)
        return
    with _compiling(kernel, model_name), \
            event.install_listener("numba:compile", _Announce(kernel, model_name)):
        kernel(*args)
