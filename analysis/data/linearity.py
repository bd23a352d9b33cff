r"""Is a growth run a linear-response experiment?  The imposed radius change against the packing's own overlaps.

The continuum theory is linear: it describes a packing whose contact network survives the growth.  A jammed
packing of soft disks holds its contacts by overlaps ``delta_ij = R_i + R_j - |x_i - x_j| > 0`` (and
``delta_iw = |x_i - c| + R_i - r_out`` at the wall); growth changes each radius by ``(phi(r_i)^a - 1) R_i``
(:func:`oddgrowth.numerics.md.growth.grow`).  When that change is comparable to the mean overlap, contacts open
and close in numbers, the pressure changes by a finite fraction and the packing rearranges and re-jams: the
response is not the linear one.  :func:`growth_to_overlap` returns the ratio of the imposed change (its largest
and its rms value over the disks) to the mean contact overlap of the packing before growth.  Below
:data:`LINEAR_GROWTH_TO_OVERLAP` a run may be linear; above it, no run of the N = 2000 packings the regime map
measured was (larger packings stay linear somewhat further).  The ratio is not sufficient: the overlaps are broadly
distributed, and the weakest contacts open long before the mean one would.  Whether a response is linear is
measured by :func:`response_collapse` (the same packing grown at several amplitudes) and :func:`contact_changes`,
as ``oddgrowth regime-map`` does.

Examples
--------
>>> from oddgrowth.theory.growth import Sphere
>>> x = [[-0.49, 0.0], [0.49, 0.0]]          # two disks of radius 0.5 overlapping by 0.02
>>> out = growth_to_overlap(x, [0.5, 0.5], 2.0, Sphere(12.0), 0.5)
>>> out["n_contacts"], round(out["mean_overlap"], 12)
(1, 0.02)
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from ...theory import validate
from ...theory.growth import GrowthField, field_from_json

__all__ = ["LINEAR_GROWTH_TO_OVERLAP", "contact_changes", "contact_overlaps", "growth_strength",
           "growth_to_overlap", "growth_to_overlap_of_run", "measured_growth_to_overlap", "rattlers",
           "response_collapse", "run_field", "without_rattlers"]

#: The largest imposed radius change, in mean contact overlaps, at which a response was linear in the regime map
#: at N = 2000 (3 seeds, P = 2, 0.2, 0.02, 0.005, a = 1/2 and 1/4: the response per unit growth strength within 5 %
#: of the smallest amplitude's; docs/regime_map/README.md): linear up to 0.018 at P = 2 and 0.023 at P = 0.2, not
#: linear from 0.053 and 0.076 there, and not linear even at 0.0034 (P = 0.02) and 0.0085 (P = 0.005).  Larger
#: packings stay linear further (N = 15000, P = 0.2: up to 0.078; P = 2, a = 1/4: 0.027), so a run above it is
#: beyond the linear range the map found at N = 2000, not shown nonlinear; one below it is not thereby linear
#: (module docstring).  The paper's growth is 0.18 (P = 2) to 8.5 (P = 0.005) at R/r_out = 6, a = 1/2.  (Was 1.0,
#: one mean overlap, before the regime map measured it.)
LINEAR_GROWTH_TO_OVERLAP = 0.02


def contact_overlaps(positions, radii, container_radius: float, center=(0.0, 0.0), *,
                     include_wall: bool = True) -> np.ndarray:
    """The overlaps ``> 0`` of every disk-disk contact (and disk-wall contact with ``include_wall``), ``[k]``.

    Shapes: ``positions`` ``[n, 2]``, ``radii`` ``[n]``, ``center`` ``[2]``; the wall is the circle of radius
    ``container_radius`` about ``center``.

    >>> contact_overlaps([[0.0, 0.0], [0.9, 0.0]], [0.5, 0.5], 1.3).round(12).tolist()  # pair 0.1, wall 0.1
    [0.1, 0.1]
    """
    x = validate.real_array("positions", positions)
    r = validate.real_array("radii", radii)
    if x.ndim != 2 or x.shape[1] != 2 or r.shape != (x.shape[0],):
        raise ValueError(f"positions {x.shape} and radii {r.shape} must be [n, 2] and [n]")
    if r.size and not np.all(r > 0):
        raise ValueError("radii must be > 0")
    container_radius = validate.positive("container_radius", container_radius)
    c = validate.real_array("center", center)
    if r.size < 1:
        return np.zeros(0)
    pairs = cKDTree(x).query_pairs(2.0 * float(r.max()), output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    pair = r[i] + r[j] - np.hypot(*(x[i] - x[j]).T)
    out = [pair[pair > 0]]
    if include_wall:
        wall = np.hypot(*(x - c).T) + r - container_radius
        out.append(wall[wall > 0])
    return np.concatenate(out)


def growth_to_overlap(positions, radii, container_radius: float, field: GrowthField, growth_exponent: float,
                      center=(0.0, 0.0), *, include_wall: bool = True) -> dict:
    """Imposed radius change over the mean contact overlap of the packing before growth (module docstring).

    Parameters
    ----------
    positions, radii : array_like [n, 2], [n]
        The jammed packing before growth (length).
    container_radius : float
        The container radius at growth (the run's ``r_out``); the field is placed on this disk.
    field : GrowthField
        The growth field; ``growth_exponent``: ``a`` of ``R_i -> R_i phi^a``.
    center : array_like [2]
    include_wall : bool
        Count the disk-wall contacts among the overlaps.

    Returns
    -------
    dict
        ``ratio_max`` (``max_i |phi_i^a - 1| R_i / mean overlap``), ``ratio_rms`` (the rms change over the mean
        overlap), ``imposed_max``, ``imposed_rms``, ``mean_overlap`` (length), ``n_contacts``, ``linear``
        (``ratio_max <`` :data:`LINEAR_GROWTH_TO_OVERLAP`).

    Raises
    ------
    ValueError
        A packing without contacts (its mean overlap is undefined), or bad arguments (naming them).
    """
    if not isinstance(field, GrowthField):
        raise TypeError(f"field={field!r} is not a GrowthField (oddgrowth.theory.growth)")
    a = validate.real_scalar("growth_exponent", growth_exponent)
    overlaps = contact_overlaps(positions, radii, container_radius, center, include_wall=include_wall)
    if overlaps.size == 0:
        raise ValueError("positions: the packing has no contacts (no overlap > 0): the growth-to-overlap ratio is "
                         "undefined")
    x = np.asarray(positions, dtype=float) - np.asarray(center, dtype=float)
    r = np.asarray(radii, dtype=float)
    placed = field.on_disk(float(container_radius))
    change = np.abs(placed.phi(np.hypot(x[:, 0], x[:, 1])) ** a - 1.0) * r
    mean = float(np.mean(overlaps))
    imposed_max, imposed_rms = float(np.max(change)), float(math.sqrt(np.mean(change**2)))
    ratio_max = imposed_max / mean
    return {"ratio_max": ratio_max, "ratio_rms": imposed_rms / mean, "imposed_max": imposed_max,
            "imposed_rms": imposed_rms, "mean_overlap": mean, "n_contacts": int(overlaps.size),
            "linear": bool(ratio_max < LINEAR_GROWTH_TO_OVERLAP), "include_wall": bool(include_wall)}


def _scalar(arrays, key):
    return np.asarray(arrays[key]).item()


def run_field(arrays) -> GrowthField:
    """The growth field a run file's arrays record (``growth_json``; a file without it: the paper's sphere of
    radius ``R``), not yet placed on its disk."""
    if "growth_json" in arrays:
        return field_from_json(str(_scalar(arrays, "growth_json")))
    return field_from_json(f'{{"name": "sphere", "R": {float(_scalar(arrays, "R"))!r}}}')


def _center(arrays) -> np.ndarray:
    return np.asarray(arrays["center"], dtype=float) if "center" in arrays else np.zeros(2)


def growth_to_overlap_of_run(arrays) -> dict:
    """:func:`growth_to_overlap` of a run file's arrays (``np.load`` of ``oddgrowth simulate``'s NPZ).

    Uses ``positions_before``, ``radii_before``, ``r_out`` (the container radius at growth), ``center``,
    ``growth_exponent`` and ``growth_json`` (:func:`run_field`).
    """
    return growth_to_overlap(arrays["positions_before"], arrays["radii_before"], float(_scalar(arrays, "r_out")),
                             run_field(arrays), float(_scalar(arrays, "growth_exponent")), _center(arrays))


#: Points on ``[0, r_out]`` at which :func:`growth_strength` takes the largest ``|phi - 1|``: the fields' ``phi``
#: are smooth on the disk or piecewise constant (the inclusion), so 4,001 points find the extremum to about
#: ``(r_out/4000)^2`` relative for a smooth one and exactly for the inclusion (its step is at ``r_in``).
STRENGTH_POINTS = 4001


def growth_strength(field: GrowthField, r_out: float) -> float:
    """``max |phi(r) - 1|`` over the disk ``0 <= r <= r_out``: the size of a growth field, whatever its shape.

    A linear response is proportional to it: :func:`response_collapse` divides displacements by it, so that runs
    of one packing under one field shape at several amplitudes (the scaled sphere, the sphere at several
    ``R / r_out``: to leading order in ``(r_out/R)^2`` one shape) fall on one curve while the response is linear.

    >>> from oddgrowth.theory.growth import Sphere
    >>> round(growth_strength(Sphere(6.0), 1.0), 6), round(growth_strength(Sphere(6.0, amplitude=0.1), 1.0), 7)
    (0.006993, 0.0006993)
    """
    if not isinstance(field, GrowthField):
        raise TypeError(f"field={field!r} is not a GrowthField (oddgrowth.theory.growth)")
    r_out = validate.positive("r_out", r_out)
    r = np.linspace(0.0, r_out, STRENGTH_POINTS)
    return float(np.max(np.abs(field.on_disk(r_out).phi(r) - 1.0)))


def _pairs(positions: np.ndarray, radii: np.ndarray) -> set:
    """The disk-disk contacts (overlap > 0) as a set of ``(i, j)``, ``i < j``."""
    if radii.size < 2:
        return set()
    pairs = cKDTree(positions).query_pairs(2.0 * float(radii.max()), output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    touching = radii[i] + radii[j] - np.hypot(*(positions[i] - positions[j]).T) > 0
    return set(zip(i[touching].tolist(), j[touching].tolist(), strict=True))


def contact_changes(positions_before, radii_before, positions_after, radii_after) -> dict:
    """How the disk-disk contact network changed on growth: contacts opened, formed, and their fraction.

    A linear response keeps the network: every contact of the packing before growth is there after it and none
    is new.  Shapes ``[n, 2]``, ``[n]`` (the same disks in the same order, before and after).

    Returns
    -------
    dict
        ``n_before``, ``n_after``, ``opened`` (contacts before that are gone after), ``formed`` (new ones),
        ``changed_fraction`` (``(opened + formed) / n_before``; NaN without contacts before).

    >>> out = contact_changes([[0, 0], [0.9, 0], [3, 0]], [0.5] * 3, [[0, 0], [1.1, 0], [2.0, 0]], [0.5] * 3)
    >>> out["opened"], out["formed"], out["changed_fraction"]
    (1, 1, 2.0)
    """
    xb = validate.real_array("positions_before", positions_before)
    xa = validate.real_array("positions_after", positions_after)
    rb = validate.real_array("radii_before", radii_before)
    ra = validate.real_array("radii_after", radii_after)
    if xb.ndim != 2 or xb.shape[1:] != (2,) or xa.shape != xb.shape or rb.shape != (xb.shape[0],) \
            or ra.shape != rb.shape:
        raise ValueError(f"positions_before {xb.shape}, positions_after {xa.shape}, radii_before {rb.shape} and "
                         f"radii_after {ra.shape} must be [n, 2], [n, 2], [n], [n]")
    before, after = _pairs(xb, rb), _pairs(xa, ra)
    opened, formed = len(before - after), len(after - before)
    return {"n_before": len(before), "n_after": len(after), "opened": opened, "formed": formed,
            "changed_fraction": (opened + formed) / len(before) if before else math.nan}


def rattlers(positions, radii, container_radius: float, center=(0.0, 0.0), *, min_contacts: int = 3) -> np.ndarray:
    """Boolean ``[n]``: the rattlers of a packing, the disks that carry no load: fewer than ``min_contacts``
    disk-disk contacts among the load-bearing disks, removed repeatedly; a disk touching the wall is never one
    (:func:`oddgrowth.numerics.md.moduli.remove_rattlers`).  In 2D a disk needs 3 contacts to be held.

    A rattler is held by no force, so its displacement on growth is not the packing's response: energy
    minimisation leaves it where it was, damped dynamics lets it coast in its cage until the stop (which bounds
    forces, not speeds: :data:`oddgrowth.numerics.md.damped.STOPPING_RULE`).

    Examples
    --------
    >>> x = [[-0.99, 0.0], [0.0, 0.0], [0.99, 0.0], [0.0, 2.5]]   # a chain of three and one free disk
    >>> rattlers(x, [0.5] * 4, 10.0).tolist()
    [True, True, True, True]
    """
    from ...numerics.md.moduli import contact_network, remove_rattlers

    x = validate.real_array("positions", positions)
    r = validate.real_array("radii", radii)
    if x.ndim != 2 or x.shape[1:] != (2,) or r.shape != (x.shape[0],):
        raise ValueError(f"positions {x.shape} and radii {r.shape} must be [n, 2] and [n]")
    x = x - np.asarray(center, dtype=float)
    at_wall = np.hypot(x[:, 0], x[:, 1]) + r >= float(container_radius)
    return ~remove_rattlers(len(r), contact_network(x, r), at_wall, min_contacts)


def without_rattlers(data, r_out: float, center):
    """``data`` (a :class:`~oddgrowth.analysis.data.displacement.DisplacementData`) without its :func:`rattlers`
    before growth, found from the grains' radii the file gives (``meta["radii_before"]``), the container radius
    ``r_out`` and the centre; a warning line says how many were left out.  ``ValueError`` when the file gives no
    radii.  Their displacement is not the packing's response (damped dynamics lets them coast, energy
    minimisation leaves them in place), so leaving them out makes the two relaxers' data comparable."""
    from dataclasses import replace

    radii = data.meta.get("radii_before")
    if radii is None:
        raise ValueError(f"{data.source}: rattlers=drop needs the grains' radii before growth, which this file does "
                         "not give (NPZ radii_before, a LAMMPS dump's radius or diameter column, GSD diameters)")
    drop = rattlers(data.positions_before, radii, r_out, center)
    meta = {k: (np.asarray(v)[~drop] if k in ("radii_before", "radii_after") and v is not None else v)
            for k, v in data.meta.items()}
    note = (f"{data.source}: {int(drop.sum())} rattlers (disks with fewer than 3 load-bearing contacts before "
            "growth) left out")
    return replace(data, positions_before=data.positions_before[~drop], positions_after=data.positions_after[~drop],
                   ids=None if data.ids is None else data.ids[~drop], meta=meta, warnings=(*data.warnings, note))


def _displacement(arrays) -> np.ndarray:
    return np.asarray(arrays["positions_after"], dtype=float) - np.asarray(arrays["positions_before"], dtype=float)


def response_collapse(reference, other, *, bins: int | None = None, without_rattlers: bool = False) -> dict:
    """How far run ``other``'s response per unit growth strength is from run ``reference``'s (same packing).

    Both are run files' arrays (``np.load`` of simulate's NPZ) that grew one jammed packing (same
    ``positions_before``): in linear response ``d / s`` (``s``: :func:`growth_strength` of each run's field) is the
    same field for every amplitude of one field shape.  The deviations are relative to the reference's:

    - ``disk_deviation``: ``|d_o/s_o - d_ref/s_ref| / |d_ref/s_ref|`` over every disk's displacement (any
      rearrangement shows here);
    - ``profile_deviation``: the same over the angle-averaged radial profile ``d_r(r)`` the theory is fitted to
      (:func:`~oddgrowth.analysis.data.profiles.radial_profile`, ``bins`` bins, its default when None);
    - ``tangential_deviation``: of the profile ``d_theta(r)``, relative to the reference's ``|d_r|`` (its own size
      is the noise of disorder, so relative to itself it says little);
    - ``strength``, ``reference_strength``.

    ``without_rattlers``: leave out the reference packing's :func:`rattlers` (before growth) from every deviation.

    Raises ``ValueError`` when the two runs did not start from one packing, or the reference did not move.
    """
    from .profiles import DEFAULT_BINS, radial_components, radial_profile

    xr, xo = (np.asarray(a["positions_before"], dtype=float) for a in (reference, other))
    if xr.shape != xo.shape or not np.array_equal(xr, xo):
        raise ValueError("other: the two runs did not grow one packing (their positions_before differ)")
    s_ref = growth_strength(run_field(reference), float(_scalar(reference, "r_out")))
    s_other = growth_strength(run_field(other), float(_scalar(other, "r_out")))
    keep = np.ones(xr.shape[0], dtype=bool)
    if without_rattlers:
        keep = ~rattlers(xr, reference["radii_before"], float(_scalar(reference, "r_out")), _center(reference))
    d_ref, d_other = _displacement(reference)[keep] / s_ref, _displacement(other)[keep] / s_other
    size = float(np.linalg.norm(d_ref))
    if not size > 0:
        raise ValueError("reference: its disks did not move (no response to compare with)")

    def profile(arrays, s):
        r_out = float(_scalar(arrays, "r_out"))
        p = radial_profile(radial_components(arrays["positions_before"][keep], arrays["positions_after"][keep],
                                             _center(arrays), r_out), r_out,
                           bins=DEFAULT_BINS if bins is None else bins)
        return p.d_r / s, p.d_theta / s

    pr_ref, pt_ref = profile(reference, s_ref)
    pr_other, pt_other = profile(other, s_other)
    if pr_ref.shape != pr_other.shape:  # sparse bins merged differently: compare on the reference's bins only
        raise ValueError("other: its profile has other bins than the reference's (merged sparse bins)")
    norm = float(np.linalg.norm(pr_ref))
    return {"disk_deviation": float(np.linalg.norm(d_other - d_ref)) / size,
            "profile_deviation": float(np.linalg.norm(pr_other - pr_ref)) / norm,
            "tangential_deviation": float(np.linalg.norm(pt_other - pt_ref)) / norm,
            "strength": s_other, "reference_strength": s_ref}


def measured_growth_to_overlap(positions, radii_before, radii_after, container_radius: float,
                               center=(0.0, 0.0)) -> dict:
    """:func:`growth_to_overlap` from the radii a data file gives before and after growth, whatever the field.

    The imposed change is ``|R_after - R_before|`` per disk, the overlaps those of the disk-disk contacts of the
    packing before growth (the wall left out: a file's container radius may be a fit's ``r_out`` rather than the
    wall's, and the bulk's contacts are what a linear response must keep).  Keys as :func:`growth_to_overlap`.

    >>> out = measured_growth_to_overlap([[-0.49, 0.0], [0.49, 0.0]], [0.5, 0.5], [0.5002, 0.5], 2.0)
    >>> round(out["ratio_max"], 9), out["linear"]
    (0.01, True)
    """
    before = validate.real_array("radii_before", radii_before)
    after = validate.real_array("radii_after", radii_after)
    if before.shape != after.shape:
        raise ValueError(f"radii_before {before.shape} and radii_after {after.shape} must have one shape")
    overlaps = contact_overlaps(positions, before, container_radius, center, include_wall=False)
    if overlaps.size == 0:
        raise ValueError("positions: the packing has no contacts (no overlap > 0): the growth-to-overlap ratio is "
                         "undefined")
    change = np.abs(after - before)
    mean = float(np.mean(overlaps))
    imposed_max, imposed_rms = float(np.max(change)), float(math.sqrt(np.mean(change**2)))
    ratio_max = imposed_max / mean
    return {"ratio_max": ratio_max, "ratio_rms": imposed_rms / mean, "imposed_max": imposed_max,
            "imposed_rms": imposed_rms, "mean_overlap": mean, "n_contacts": int(overlaps.size),
            "linear": bool(ratio_max < LINEAR_GROWTH_TO_OVERLAP), "include_wall": False}
