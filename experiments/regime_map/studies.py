"""The four studies of the regime map as sweeps: what is simulated, at which sizes, with which probes.

- **Linear response** (:func:`linear_specs`): the scaled sphere ``Sphere(R, amplitude=E)`` at the paper's
  ``R / r_out = 6`` over the mode's amplitudes (at least two decades), and the paper's sphere over ``R / r_out`` up
  to 48 (its own amplitude knob: ``phi - 1`` scales as ``(r_out/R)^2``), at every pressure, seed and growth
  exponent of the mode, on one jammed packing per ``(N, pressure, seed)``.
- **Probe independence** (:func:`probe_specs`): on the same packings, the sphere, the area-preserving Gaussian
  bump at two widths and the inflated inclusion, each at the growth strength (``max |phi - 1|``,
  :func:`~oddgrowth.analysis.data.linearity.growth_strength`) the linear study found linear at that pressure.
- **System size** (:func:`size_specs`): the sphere at that strength over the mode's ``N`` at its size pressures.
- **Moduli**: every packing's own bulk and shear moduli (:func:`~oddgrowth.numerics.md.moduli.moduli`), no sweep.

The probes' and the sizes' amplitude depends on the linear study's result, so the regime map runs its sweeps in
two stages into one folder: the second stage resumes the first's runs and shares their packings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ...theory.growth import GaussianBump, Sphere
from ..sweeps import SweepSpec
from ..sweeps.spec import MAX_N, MIN_N, _float_list

__all__ = ["MODES", "REFERENCE_R_RATIO", "Config", "config", "gaussian_amplitude", "inclusion_delta", "linear_specs",
           "nominal_r_out", "probe_specs", "size_specs", "sphere_amplitude"]

#: The paper's R_curv / r_out (450 / 75): the scaled sphere's shape, the probes' and the sizes' sphere.
REFERENCE_R_RATIO = 6.0
#: The Gaussian bump's widths and the inclusion's radius, as fractions of the nominal container radius
#: (``75 sqrt(N / 15000)``): a bump well inside the disk and one reaching its edge, an inclusion of a few grains'
#: radius (about 8 grains at N = 2000) that leaves most of the disk as the annulus the inclusion model describes.
WIDTH_FRACTIONS = (0.25, 0.5)
INCLUSION_FRACTION = 0.2
#: Significant digits of a chosen probe amplitude (it enters run names: ``gaussian_A0.0123_W6.85``).
AMPLITUDE_DIGITS = 3

#: The sizes of each mode.  ``linear_N``: packing sizes of the linear and probe studies; ``amplitudes``: the
#: scaled sphere's (at :data:`REFERENCE_R_RATIO`); ``R_ratios``: the paper's sphere's curvature series;
#: ``sizes`` and ``size_pressures``: the system-size study.  Quick runs in 3-4 min on 2 cores
#: (BENCHMARKS.md ``regime-map --quick``); full is the issue's sizes (hours: the N = 60000 packings).
MODES: dict[str, dict[str, Any]] = {
    "quick": {"linear_N": (2000,), "seeds": (1, 2), "pressures": (2.0, 0.005),
              "amplitudes": (0.001, 0.01, 0.1, 1.0), "R_ratios": (24.0,), "growth_exponents": (0.5, 0.25),
              "sizes": (500, 1000, 2000), "size_pressures": (2.0, 0.005)},
    "full": {"linear_N": (2000, 15000), "seeds": (1, 2, 3), "pressures": (2.0, 0.2, 0.02, 0.005),
             "amplitudes": (0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0), "R_ratios": (12.0, 24.0, 48.0),
             "growth_exponents": (0.5, 0.25), "sizes": (2000, 4000, 15000, 30000, 60000),
             "size_pressures": (2.0, 0.005)},
}
#: Growth exponent of the probe and size studies (the printed PDE's: radii by phi^(1/2)).
MAIN_GROWTH_EXPONENT = 0.5


@dataclass(frozen=True)
class Config:
    """The sizes of one regime map (a mode's :data:`MODES` entry with the caller's overrides)."""

    mode: str
    linear_N: tuple[int, ...]
    seeds: tuple[int, ...]
    pressures: tuple[float, ...]
    amplitudes: tuple[float, ...]
    R_ratios: tuple[float, ...]
    growth_exponents: tuple[float, ...]
    sizes: tuple[int, ...]
    size_pressures: tuple[float, ...]
    engine: str | None = None
    relaxer: tuple = ()

    def to_dict(self) -> dict:
        return {"mode": self.mode, "linear_N": list(self.linear_N), "seeds": list(self.seeds),
                "pressures": list(self.pressures), "amplitudes": list(self.amplitudes),
                "R_ratios": list(self.R_ratios), "growth_exponents": list(self.growth_exponents),
                "sizes": list(self.sizes), "size_pressures": list(self.size_pressures),
                "engine": self.engine or "", "relaxer": dict(self.relaxer)}


def _ints(name: str, values, bounds: tuple[int, int] | None = None) -> tuple[int, ...]:
    out = []
    for v in values:
        if isinstance(v, bool) or not isinstance(v, int):
            raise ValueError(f"{name}: {v!r} must be an integer")
        if bounds and not bounds[0] <= v <= bounds[1]:
            raise ValueError(f"{name}: {v} must be in [{bounds[0]}, {bounds[1]}] (disks per packing)")
        out.append(v)
    if not out:
        raise ValueError(f"{name}: the list is empty; give at least one value")
    return tuple(out)


def _floats(name: str, values, *, empty: bool = False) -> tuple[float, ...]:
    """The sweep spec's own check of a list of positive numbers (an empty one allowed with ``empty``)."""
    values = tuple(values)
    return () if empty and not values else _float_list(name, values, lower=0.0)


def config(mode: str = "quick", *, engine: str | None = None, relaxer: dict | None = None,
           **overrides) -> Config:
    """The :class:`Config` of ``mode`` with ``overrides`` (any of its list fields: ``linear_N``, ``seeds``,
    ``pressures``, ``amplitudes``, ``R_ratios``, ``growth_exponents``, ``sizes``, ``size_pressures``; None keeps
    the mode's; ``R_ratios`` may be empty: no curvature series).  The size pressures must be among the pressures
    (their probe strength comes from the linear study there), the amplitudes need two (a collapse needs a
    reference), and every list is checked by the sweeps too.

    >>> config("quick", amplitudes=(0.1,))
    Traceback (most recent call last):
    ...
    ValueError: amplitudes: 0.1 must be at least two values (the smallest is the linear reference of the others)
    """
    if mode not in MODES:
        raise ValueError(f"mode={mode!r} must be one of {', '.join(MODES)}")
    cfg = {**MODES[mode], **{k: v for k, v in overrides.items() if v is not None}}
    unknown = set(cfg) - set(MODES[mode])
    if unknown:
        raise TypeError(f"config() got unknown sizes {sorted(unknown)} (allowed: {', '.join(MODES[mode])})")
    disks = (MIN_N, MAX_N)
    out = Config(mode=mode, linear_N=_ints("linear_N", cfg["linear_N"], disks), seeds=_ints("seeds", cfg["seeds"]),
                 pressures=_floats("pressures", cfg["pressures"]), amplitudes=_floats("amplitudes", cfg["amplitudes"]),
                 R_ratios=_floats("R_ratios", cfg["R_ratios"], empty=True),
                 growth_exponents=_floats("growth_exponents", cfg["growth_exponents"]),
                 sizes=_ints("sizes", cfg["sizes"], disks),
                 size_pressures=_floats("size_pressures", cfg["size_pressures"]),
                 engine=engine, relaxer=tuple(sorted((relaxer or {}).items())))
    if len(set(out.amplitudes)) < 2:
        raise ValueError(f"amplitudes: {','.join(f'{v:g}' for v in out.amplitudes)} must be at least two values "
                         "(the smallest is the linear reference of the others)")
    if not set(out.size_pressures) <= set(out.pressures):
        raise ValueError(f"size_pressures: {','.join(f'{v:g}' for v in out.size_pressures)} must be among the "
                         f"pressures {','.join(f'{v:g}' for v in out.pressures)} (the linear study sets their "
                         "growth strength)")
    if MAIN_GROWTH_EXPONENT not in out.growth_exponents:
        raise ValueError(f"growth_exponents: {','.join(f'{v:g}' for v in out.growth_exponents)} must include "
                         f"{MAIN_GROWTH_EXPONENT:g} (the probe and size studies' exponent)")
    return out


def _spec(cfg: Config, **fields) -> SweepSpec:
    return SweepSpec(seeds=cfg.seeds, engine=cfg.engine, **dict(cfg.relaxer), **fields)


def linear_specs(cfg: Config) -> list[SweepSpec]:
    """The linear-response study: per ``linear_N``, the scaled sphere over the amplitudes at
    :data:`REFERENCE_R_RATIO` and the paper's sphere over the ``R_ratios``, every pressure and exponent."""
    specs = []
    for n in cfg.linear_N:
        specs.append(_spec(cfg, N=n, pressures=cfg.pressures, R_ratios=(REFERENCE_R_RATIO,),
                           amplitudes=tuple(sorted(set(cfg.amplitudes))), growth_exponents=cfg.growth_exponents))
        if cfg.R_ratios:
            specs.append(_spec(cfg, N=n, pressures=cfg.pressures, R_ratios=cfg.R_ratios,
                               growth_exponents=cfg.growth_exponents))
    return specs


def nominal_r_out(N: int) -> float:
    """The container radius the simulation aims at, ``75 sqrt(N / 15000)`` (disk-radius units)."""
    return 75.0 * math.sqrt(N / 15000.0)


def _rounded(x: float) -> float:
    return float(f"{x:.{AMPLITUDE_DIGITS}g}")


def sphere_amplitude(strength: float) -> float:
    """The scaled sphere's amplitude ``E`` (at :data:`REFERENCE_R_RATIO`) of growth strength ``strength``: the
    scanned amplitude when ``strength`` is one of the scan's (the strength is ``E`` times the paper's)."""
    paper = Sphere(REFERENCE_R_RATIO).on_disk(1.0)
    from ...analysis.data.linearity import growth_strength

    return _rounded(strength / growth_strength(paper, 1.0))


def gaussian_amplitude(strength: float, width: float, r_out: float) -> float:
    """The Gaussian bump's ``A`` whose ``max |phi - 1|`` on the disk of radius ``r_out`` is ``strength``."""
    from ...analysis.data.linearity import growth_strength

    return _rounded(strength / growth_strength(GaussianBump(1.0, width), r_out))


def inclusion_delta(strength: float, r_in: float) -> float:
    """The inclusion's edge displacement ``delta`` with ``phi - 1 = (1 + delta/r_in)^2 - 1 = strength``."""
    return _rounded(r_in * (math.sqrt(1.0 + strength) - 1.0))


def probe_specs(cfg: Config, strengths: dict[float, float]) -> list[SweepSpec]:
    """The probe study: at each pressure and ``linear_N``, the sphere (at :data:`REFERENCE_R_RATIO`), the
    Gaussian bump at :data:`WIDTH_FRACTIONS` of the nominal ``r_out`` and the inclusion at
    :data:`INCLUSION_FRACTION`, each at the growth strength ``strengths[pressure]``, exponent 1/2."""
    specs = []
    for n in cfg.linear_N:
        r_out = nominal_r_out(n)
        for p in cfg.pressures:
            s = strengths[p]
            common = {"N": n, "pressures": (p,), "growth_exponents": (MAIN_GROWTH_EXPONENT,)}
            specs.append(_spec(cfg, R_ratios=(REFERENCE_R_RATIO,), amplitudes=(sphere_amplitude(s),), **common))
            for fraction in WIDTH_FRACTIONS:
                w = _rounded(fraction * r_out)
                specs.append(_spec(cfg, growths=("gaussian",), amplitudes=(gaussian_amplitude(s, w, r_out),),
                                   widths=(w,), **common))
            r_in = _rounded(INCLUSION_FRACTION * r_out)
            specs.append(_spec(cfg, growths=("inclusion",), r_ins=(r_in,), deltas=(inclusion_delta(s, r_in),),
                               **common))
    return specs


def size_specs(cfg: Config, strengths: dict[float, float]) -> list[SweepSpec]:
    """The size study: the sphere at ``strengths[pressure]`` over ``sizes`` at each of ``size_pressures``."""
    return [_spec(cfg, N=n, pressures=(p,), R_ratios=(REFERENCE_R_RATIO,),
                  amplitudes=(sphere_amplitude(strengths[p]),), growth_exponents=(MAIN_GROWTH_EXPONENT,))
            for p in cfg.size_pressures for n in cfg.sizes]

