r"""The MD inner loops compiled with numba (optional extra ``fast``), bitwise the numpy code's results.

numpy evaluates the Hertz pair sum of :func:`.forces.hertz_neighbor_list` in array passes: two gathers of
the centres, the overlap, the force law, two scatter-adds (``np.bincount``) and their difference, each a
temporary array the size of the candidate list.  :func:`hertz_pairs` does the same arithmetic in one
loop over the pairs and one for the two sums.  It is an *implementation*, not a second force law: every
operation is the one the numpy kernel performs, in the same order (pair ``k`` adds ``f_k`` to the sum on
``i_k`` and, in a second sum, to the sum on ``j_k``, pairs in list order; the force is the first sum
minus the second, as ``bincount(i) - bincount(j)``), so the two give **bitwise identical** forces.  The
same holds for the other compiled passes, each the twin of a few numpy lines: :func:`wall_overlaps`
(:func:`.wall.wall_contacts`), :func:`max_norm_squared` (:func:`.forces.max_particle_force` and
:func:`.neighbors.needs_rebuild`), :func:`kick_drift` and :func:`mix` (the FIRE updates of :mod:`.fire`
and :mod:`.barostat`).  Only elementwise arithmetic and maxima are compiled; every sum whose order numpy
or BLAS chooses (the energy ``0.4 sum delta f``, the dot products) stays numpy's.  So a run's output does
not depend on whether numba is installed (tests/test_md_jit.py: forces, energies, barostat, FIRE and
damped runs; bench_md_protocol compares whole paper-size outputs).  numba compiles without fast-math,
so no multiply-add is fused.

``pip install ".[fast]"`` installs numba; without it :data:`AVAILABLE` is False and the numpy code runs.
Which code runs is a value passed in, a :class:`~.kernel.Kernel` carried by the disks (:mod:`.kernel`), never
a switch of this module; ``ODDGROWTH_KERNEL`` (read once by the command line, :func:`kernel_choice`) chooses
``auto`` (default: numba when installed), ``numpy`` or ``numba`` (an error when numba is missing).
BENCHMARKS.md, bench_md_kernel: the time per call and per barostat step; bench_md_protocol: whole runs.
The first call in a process compiles every loop for every argument type the MD passes (a few seconds; numba
caches the machine code on disk, and later processes load it), with Ctrl-C and SIGTERM held until that is done
(:func:`interrupts_deferred`).
"""

from __future__ import annotations

import functools
import importlib.util
import os
import types
import warnings

import numpy as np

from ..._signals import DEFERRED_SIGNALS, interrupts_deferred

__all__ = [
    "AVAILABLE",
    "DEFERRED_SIGNALS",
    "KERNELS",
    "KERNEL_VARIABLE",
    "hertz_pairs",
    "import_problem",
    "interrupts_deferred",
    "kernel_choice",
    "kick_drift",
    "max_norm_squared",
    "mix",
    "wall_overlaps",
]

#: Environment variable that selects the pair-force kernel.
KERNEL_VARIABLE = "ODDGROWTH_KERNEL"
KERNELS = ("auto", "numpy", "numba")

#: numba is installed (found, not yet imported: it is imported when a kernel is chosen, see :func:`kernel_choice`;
#: the verbs that run no MD never import this module).
AVAILABLE = importlib.util.find_spec("numba") is not None


@functools.cache
def import_problem() -> str:
    """Why numba cannot be imported (``""`` when it can; e.g. an installed numba too old for this numpy)."""
    try:
        import numba  # noqa: F401
    except Exception as exc:  # ImportError, or what a broken installation raises on import
        return f"{type(exc).__name__}: {exc}".splitlines()[0]
    return ""


def kernel_choice(environ=None, what: str = KERNEL_VARIABLE) -> str:
    """``"numba"`` or ``"numpy"``: the kernel that ``ODDGROWTH_KERNEL`` (default ``auto``) selects.

    ``auto`` takes numba when it is installed and imports; if it is installed but cannot be imported, ``auto``
    warns and runs numpy (the results are the same) and ``numba`` is an error naming the cause.  ``what``:
    the name the errors give the value (the variable, or the library's argument ``kernel``).

    Examples
    --------
    >>> kernel_choice({"ODDGROWTH_KERNEL": "numpy"})
    'numpy'
    >>> kernel_choice({"ODDGROWTH_KERNEL": "fortran"})
    Traceback (most recent call last):
    ...
    ValueError: ODDGROWTH_KERNEL='fortran' is not one of 'auto', 'numpy', 'numba'
    """
    value = (os.environ if environ is None else environ).get(KERNEL_VARIABLE, "auto")
    if value not in KERNELS:
        raise ValueError(f"{what}={value!r} is not one of " + ", ".join(repr(k) for k in KERNELS))
    if value == "numpy":
        return value
    if not AVAILABLE:
        if value == "numba":
            raise ValueError(f"{what}='numba' but numba is not installed (pip install \".[fast]\")")
        return "numpy"
    problem = import_problem()
    if problem:
        if value == "numba":
            raise ValueError(f"{what}='numba' but numba cannot be imported ({problem})")
        warnings.warn(f"numba is installed but cannot be imported ({problem}); the numpy kernel runs "
                      f"(the same results, slower; {KERNEL_VARIABLE}=numpy silences this)", RuntimeWarning,
                      stacklevel=2)
        return "numpy"
    return "numba"


def _pair_forces(z, i, j, radius_sum, sqrt_r_eff, kn, v, damping, delta_out, force_out, fx, fy):
    # z, v: complex centres and velocities [n]; damping = gamma_n m_eff, used only when v is given
    # (numba compiles one loop for v = None and one for an array).  The steps and their order are those of
    # forces.hertz_neighbor_list (module docstring).  No branch on the contact: a pair out of contact gets
    # delta = 0, hence f = 0, as in numpy (branching on it costs more than the arithmetic it saves).
    for k in range(i.size):
        dz = z[i[k]] - z[j[k]]
        dx = dz.real
        dy = dz.imag
        dist = np.sqrt(dx * dx + dy * dy)
        delta = max(radius_sum[k] - dist, 0.0)
        root = np.sqrt(delta) * sqrt_r_eff[k]
        f = kn * delta * root
        delta_out[k] = delta
        force_out[k] = f  # the elastic force (the energy's)
        if v is not None:
            dv = v[i[k]] - v[j[k]]
            v_n = (dv.real * dx + dv.imag * dy) / dist
            f = f - root * damping * v_n
        scale = f / dist
        fx[k] = dx * scale
        fy[k] = dy * scale


def _scatter(i, j, fx, fy, sum_i, sum_j):
    # the two sums of np.bincount(scatter_i) and np.bincount(scatter_j), pairs in list order
    for k in range(i.size):
        a = 2 * i[k]
        b = 2 * j[k]
        sum_i[a] += fx[k]
        sum_i[a + 1] += fy[k]
        sum_j[b] += fx[k]
        sum_j[b + 1] += fy[k]


def _wall_overlaps(positions, radii, container_radius, index, distance, overlap):
    # wall.wall_contacts: s = sqrt(x^2 + y^2), overlap = (s + R) - Rc, the disks with overlap > 0 in index order
    count = 0
    for k in range(radii.size):
        x = positions[k, 0]
        y = positions[k, 1]
        s = np.sqrt(x * x + y * y)
        delta = s + radii[k] - container_radius
        if delta > 0.0:
            index[count] = k
            distance[count] = s
            overlap[count] = delta
            count += 1
    return count


def _max_norm_squared(a):
    # max_k (a_k0^2 + a_k1^2) of an [n, 2] array (forces.max_particle_force; 0 for n = 0)
    best = 0.0
    for k in range(a.shape[0]):
        q = a[k, 0] * a[k, 0] + a[k, 1] * a[k, 1]
        if q > best:
            best = q
        elif q != q:
            return q  # NaN, as np.max
    return best


def _max_shifted_norm_squared(a, scale, b):
    # max_k |a_k - scale b_k|^2 (neighbors.needs_rebuild's displacement from the affinely moved reference)
    best = 0.0
    for k in range(a.shape[0]):
        x = a[k, 0] - scale * b[k, 0]
        y = a[k, 1] - scale * b[k, 1]
        q = x * x + y * y
        if q > best:
            best = q
        elif q != q:
            return q  # NaN, as np.max
    return best


def _kick_drift(positions, velocities, forces, kick, dt, scale, u, x):
    # FIRE's semi-implicit Euler step: u = v + kick F, x = (r + dt u) scale (barostat.step, fire.step)
    for k in range(positions.shape[0]):
        for d in range(2):
            w = velocities[k, d] + kick * forces[k, d]
            u[k, d] = w
            x[k, d] = (positions[k, d] + dt * w) * scale


def _mix(u, forces, keep, push, out):
    # FIRE's velocity mixing: out = keep u + push F
    for k in range(u.shape[0]):
        for d in range(2):
            out[k, d] = keep * u[k, d] + push * forces[k, d]


# interrupts_deferred: the one implementation is oddgrowth._signals' (also used around forks in the analysis)


#: The loops :func:`_compiled` compiles, in the order of its tuple.
_LOOPS = (_pair_forces, _scatter, _wall_overlaps, _max_norm_squared, _max_shifted_norm_squared, _kick_drift, _mix)


@functools.cache
def _compiled():
    import numba

    with interrupts_deferred():
        # cache=True: the machine code is kept beside this file (or in numba's user cache) for the next process;
        # error_model="numpy": a division by zero gives inf or NaN as in numpy (forces._check_finite names the
        # cause), not numba's default ZeroDivisionError from inside the loop
        kernels = tuple(numba.njit(cache=True, nogil=True, error_model="numpy")(fn) for fn in _LOOPS)
        _warm_up(kernels)
    return kernels


def _warm_up(kernels) -> None:
    """Compile (or load) every kernel for the argument types the MD passes (numba compiles on the first call per
    type), so that no compilation is left for the run's first steps (see :func:`interrupts_deferred`)."""
    pair_forces, scatter, wall, max_norm, max_shifted, kick, mix_ = kernels
    positions = np.array([[0.0, 0.0], [1.5, 0.0]])
    z = positions.view(np.complex128).reshape(-1)
    pairs = types.SimpleNamespace(i=np.array([0], dtype=np.int64), j=np.array([1], dtype=np.int64),
                                  radius_sum=np.array([2.0]), sqrt_r_eff=np.array([np.sqrt(0.5)]))
    out = [np.empty(1) for _ in range(4)]
    for v, damping in ((None, 0.0), (np.zeros(2, dtype=np.complex128), 1.0)):  # elastic, and damped dynamics
        pair_forces(z, pairs.i, pairs.j, pairs.radius_sum, pairs.sqrt_r_eff, 1.0, v, damping, *out)
    scatter(pairs.i, pairs.j, out[2], out[3], np.zeros(4), np.zeros(4))
    # numba types read-only arrays apart; the MD passes the disks' radii and the reference positions read-only
    frozen, radii_frozen = positions.copy(), np.ones(2)
    frozen.flags.writeable = radii_frozen.flags.writeable = False
    for radii in (np.ones(2), radii_frozen):
        wall(positions, radii, 2.0, np.empty(2, dtype=np.int64), np.empty(2), np.empty(2))
    max_norm(positions)
    for reference in (positions, frozen):
        max_shifted(positions, 1.0, reference)
    kick(positions, positions, positions, 1.0, 1.0, 1.0, np.empty_like(positions), np.empty_like(positions))
    mix_(positions, positions, 1.0, 1.0, np.empty_like(positions))


def hertz_pairs(z, nlist, kn: float, v=None, damping: float = 0.0):
    """``(forces [n, 2], delta [m], f [m])``: pair forces summed on the disks, and each pair's overlap and
    normal force (for the energy), from complex centres ``z`` ``[n]`` (and velocities ``v`` when
    ``damping = gamma_n m_eff`` is not 0).  The compiled loop of the module docstring; requires numba.
    """
    if not AVAILABLE:
        raise RuntimeError("numba is not installed (pip install \".[fast]\")")
    pair_forces, scatter = _compiled()[:2]
    n = z.size
    m = nlist.i.size
    delta = np.empty(m)
    force = np.empty(m)
    fx = np.empty(m)
    fy = np.empty(m)
    pair_forces(z, nlist.i, nlist.j, nlist.radius_sum, nlist.sqrt_r_eff, float(kn), v, float(damping),
                delta, force, fx, fy)
    sum_i = np.zeros(2 * n)
    sum_j = np.zeros(2 * n)
    scatter(nlist.i, nlist.j, fx, fy, sum_i, sum_j)
    sum_i -= sum_j
    return sum_i.reshape(n, 2), delta, force


def wall_overlaps(positions, radii, container_radius: float):
    """``(index, s, overlap)`` of the disks with ``overlap = |r_i| + R_i - Rc > 0``, in index order (the compiled
    pass of :func:`.wall.wall_contacts`); requires numba."""
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    n = radii.size
    index = np.empty(n, dtype=np.int64)
    distance = np.empty(n)
    overlap = np.empty(n)
    count = _compiled()[2](positions, radii, float(container_radius), index, distance, overlap)
    return index[:count], distance[:count], overlap[:count]


def max_norm_squared(a, scale: float = 1.0, b=None) -> float:
    """``max_k |a_k|^2``, or ``max_k |a_k - scale b_k|^2`` with ``b``, of ``[n, 2]`` arrays; requires numba."""
    a = np.ascontiguousarray(a, dtype=np.float64)
    if b is None:
        return float(_compiled()[3](a))
    return float(_compiled()[4](a, float(scale), np.ascontiguousarray(b, dtype=np.float64)))


def kick_drift(positions, velocities, forces, kick: float, dt: float, scale: float = 1.0):
    """``(u, x)``: ``u = v + kick F`` and ``x = (r + dt u) scale``, each ``[n, 2]`` (one compiled pass; FIRE's step
    in :mod:`.fire` and :mod:`.barostat`, ``scale`` the barostat's affine factor); requires numba."""
    positions, velocities, forces = (np.ascontiguousarray(a, dtype=np.float64) for a in (positions, velocities, forces))
    u = np.empty_like(positions)
    x = np.empty_like(positions)
    _compiled()[5](positions, velocities, forces, float(kick), float(dt), float(scale), u, x)
    return u, x


def mix(u, forces, keep: float, push: float):
    """``keep u + push F`` ``[n, 2]`` (FIRE's velocity mixing, one compiled pass); requires numba."""
    out = np.empty_like(u)
    _compiled()[6](np.ascontiguousarray(u, dtype=np.float64), np.ascontiguousarray(forces, dtype=np.float64),
                   float(keep), float(push), out)
    return out
