r"""Is a growth run a linear-response experiment?  The imposed radius change against the packing's own overlaps.

The continuum theory is linear: it describes a packing whose contact network survives the growth.  A jammed
packing of soft disks holds its contacts by overlaps ``delta_ij = R_i + R_j - |x_i - x_j| > 0`` (and
``delta_iw = |x_i - c| + R_i - r_out`` at the wall); growth changes each radius by ``(phi(r_i)^a - 1) R_i``
(:func:`oddgrowth.numerics.md.growth.grow`).  When that change is comparable to the mean overlap, contacts open
and close in numbers, the pressure changes by a finite fraction and the packing rearranges and re-jams: the
response is not the linear one.  :func:`growth_to_overlap` returns the ratio of the imposed change (its largest
and its rms value over the disks) to the mean contact overlap of the packing before growth.  Below
:data:`LINEAR_GROWTH_TO_OVERLAP` (the largest change smaller than the mean overlap) a run is taken as linear.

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

__all__ = ["LINEAR_GROWTH_TO_OVERLAP", "contact_overlaps", "growth_to_overlap", "growth_to_overlap_of_run",
           "measured_growth_to_overlap"]

#: A run is in the linear regime when the largest imposed radius change is below this many mean contact overlaps:
#: then no contact can be opened by the growth of one of its disks alone.  Measured on tests/data/fits (N = 2000,
#: R/r_out = 6, a = 1/2): 0.18 at P = 2 (rms 0.08), 8.5 at P = 0.005 (rms 3.9), where growth lowers the pressure
#: by 60 % (issue 30).
LINEAR_GROWTH_TO_OVERLAP = 1.0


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


def growth_to_overlap_of_run(arrays) -> dict:
    """:func:`growth_to_overlap` of a run file's arrays (``np.load`` of ``oddgrowth simulate``'s NPZ).

    Uses ``positions_before``, ``radii_before``, ``r_out`` (the container radius at growth), ``center``,
    ``growth_exponent`` and ``growth_json`` (a file without it: the paper's sphere of radius ``R``).
    """
    def scalar(key):
        return np.asarray(arrays[key]).item()

    if "growth_json" in arrays:
        field = field_from_json(str(scalar("growth_json")))
    else:
        field = field_from_json(f'{{"name": "sphere", "R": {float(scalar("R"))!r}}}')
    center = np.asarray(arrays["center"], dtype=float) if "center" in arrays else np.zeros(2)
    return growth_to_overlap(arrays["positions_before"], arrays["radii_before"], float(scalar("r_out")), field,
                             float(scalar("growth_exponent")), center)


def measured_growth_to_overlap(positions, radii_before, radii_after, container_radius: float,
                               center=(0.0, 0.0)) -> dict:
    """:func:`growth_to_overlap` from the radii a data file gives before and after growth, whatever the field.

    The imposed change is ``|R_after - R_before|`` per disk, the overlaps those of the disk-disk contacts of the
    packing before growth (the wall left out: a file's container radius may be a fit's ``r_out`` rather than the
    wall's, and the bulk's contacts are what a linear response must keep).  Keys as :func:`growth_to_overlap`.

    >>> out = measured_growth_to_overlap([[-0.49, 0.0], [0.49, 0.0]], [0.5, 0.5], [0.51, 0.5], 2.0)
    >>> round(out["ratio_max"], 9), out["linear"]
    (0.5, True)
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
