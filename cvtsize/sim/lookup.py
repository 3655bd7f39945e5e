"""The simulation kernel's access to its arrays: numba's compile options, arrays without
reference counts, interpolation in the uniform ratio and (ratio × Ψ) tables (numba; imported
only when a simulation runs).

Functions
---------
uncounted(plant, ctrl), uncounted_work(out)   the records' arrays without reference counts
lin(table, u, n), lin2(table, row, u, n)      linear interpolation at ratio coordinate u
cell(grid, u, psi), bilin(table, cell)        bilinear interpolation in a (ratio × Ψ) table
constants(coeff, u, n, c)                     the shift model's constants at u into c
"""
from __future__ import annotations

import numba
from numba.core import cgutils
from numba.extending import intrinsic

from .records import Controller, Plant, Valve

#: numba's options: x/0 → inf/nan as numpy (the stage checks the run stayed defined), cached
#: on disk, without the GIL (runs of one process may share its cores as threads).  Two kinds of function (measured: tests/benchmarks/simulation.py --compile):
#: a leaf (``LEAF``) is compiled once, cached, and shared by every model's kernel, which links
#: it in — it is small, so LLVM inlines it (its arrays come uncounted, see ``uncounted``); a
#: part (``PART``) numba copies into the kernel (numba IR inlining): LLVM would leave it a
#: call, and a call per step costs ~40 % of the run, but each model's kernel compiles it again
OPTS = dict(cache=True, error_model="numpy", nogil=True)
LEAF = OPTS
PART = dict(OPTS, inline="always")
#: the bilinear tables' upper clamp, just inside their last cell
_EDGE = 1.000001


@intrinsic
def _uncounted(typingctx, arr):
    """A view of ``arr`` without its reference count.  numba counts a reference (an atomic
    increment and decrement) for every array handed to a compiled call; the kernel's arrays
    live as long as the call that got them from Python, so its steps take them uncounted."""
    def codegen(context, builder, sig, args):
        from numba.np.arrayobj import make_array   # compiling only: a cached kernel skips it

        src = make_array(sig.args[0])(context, builder, value=args[0])
        dst = make_array(sig.return_type)(context, builder)
        for name in ("nitems", "itemsize", "data", "shape", "strides"):
            setattr(dst, name, getattr(src, name))
        dst.meminfo = cgutils.get_null_value(dst.meminfo.type)
        dst.parent = cgutils.get_null_value(dst.parent.type)
        return dst._getvalue()

    return arr(arr), codegen


@numba.njit(**PART)
def uncounted(plant, ctrl):
    """The plant's and the controller's records with every array uncounted (``_uncounted``)."""
    v, u = plant.valve, _uncounted
    valve = Valve(u(v.Ad), u(v.Bd), u(v.Cd), v.Dd, u(v.inv), v.dc)
    return (Plant(u(plant.geo), u(plant.coeff), u(plant.bad), u(plant.kappa), u(plant.kappa_ok),
                  u(plant.kappa_in), valve),
            Controller(u(ctrl.coeff), u(ctrl.kappa), u(ctrl.kappa_p)))


@numba.njit(**PART)
def uncounted_work(out):
    """The run's series, delay lines, valve states and the models' constants at a step (the
    plant's, the controller's), uncounted."""
    u = _uncounted
    return u(out.series), u(out.ring), u(out.x), u(out.c_plant), u(out.c_ctrl)


@numba.njit(**LEAF)
def lin(table, u, n):
    """Linear interpolation in a uniform 1-D table at grid coordinate u, clamped at its ends."""
    if u <= 0.0:
        return table[0]
    if u >= n - 1:
        return table[n - 1]
    i = int(u)
    t = u - i
    return table[i] * (1.0 - t) + table[i + 1] * t


@numba.njit(**LEAF)
def lin2(table, row, u, n):
    """_lin in one row of a 2-D table (no view of the row: nothing to count references of)."""
    if u <= 0.0:
        return table[row, 0]
    if u >= n - 1:
        return table[row, n - 1]
    i = int(u)
    t = u - i
    return table[row, i] * (1.0 - t) + table[row, i + 1] * t


@numba.njit(**LEAF)
def cell(g, u, psi):
    """(i, j, a, b): the (ratio × Ψ) table cell at ratio coordinate u and Ψ, clamped."""
    v = psi / g.psi_step
    if u < 0.0:
        u = 0.0
    if u > g.n_r - _EDGE:
        u = g.n_r - _EDGE
    if v < 0.0:
        v = 0.0
    if v > g.n_psi - _EDGE:
        v = g.n_psi - _EDGE
    i, j = int(u), int(v)
    return i, j, u - i, v - j


@numba.njit(**LEAF)
def bilin(table, c):
    """Bilinear interpolation in a uniform (ratio × Ψ) table in cell c = (i, j, a, b)."""
    i, j, a, b = c
    return ((1 - a) * (1 - b) * table[i, j] + a * (1 - b) * table[i + 1, j]
            + (1 - a) * b * table[i, j + 1] + a * b * table[i + 1, j + 1])


@numba.njit(**PART)
def constants(coeff, u, n, c):
    """The shift model's constants at ratio coordinate u into c (its rows interpolated)."""
    for k in range(coeff.shape[0]):
        c[k] = lin2(coeff, k, u, n)
