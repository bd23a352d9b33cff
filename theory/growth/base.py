r"""The growth-field interface: what every layer may ask of a growth field, and nothing else.

Growth assigns the reference metric ``g0 = phi(r) * eta`` to the flat disk: ``phi`` is an **area** factor.
In the equilibrium equation ``Lap d + lam grad(div d - phi) + Gamma d = 0`` a field enters only through the
radial body force ``lam * dphi/dr``; in the grain model a disk's radius is multiplied by ``phi(r_i) ** a``
(``a = 1/2`` by default: a disk's area grows by ``phi``).

A field is a value (a frozen dataclass): its own parameters plus the radius ``r_out`` of the disk it is placed
on (``None`` until it is placed: :meth:`GrowthField.on_disk`; a :class:`~oddgrowth.theory.scene.Scene` and the
solvers place it).  The solvers, the MD growth step, the fitter and the figures take a field from the scene and
call the methods below; they never test its name.  Where the numerics have a closed form for a field they
register it by the field's class (``oddgrowth.numerics``); any other field with a smooth source is solved by the
general spectral method from :meth:`GrowthField.dphi_dr` alone.

Adding a field
--------------
One file in this package with one class (``@register``), its ``name``, parameters, :meth:`check`, :meth:`phi`
and :meth:`dphi_dr`, plus its derivation in ``derivations/`` (curvature of ``phi eta``, reference area, source).
"""

from __future__ import annotations

import abc
import dataclasses
import json
from typing import Any, ClassVar

import numpy as np

from .. import validate

__all__ = ["FIELDS", "GrowthField", "field_from_dict", "field_from_json", "register"]

#: name -> class of every registered field (``--growth NAME`` on the command line, ``growth`` in an NPZ)
FIELDS: dict[str, type[GrowthField]] = {}


def register(cls: type[GrowthField]) -> type[GrowthField]:
    """Class decorator: make ``cls`` known by its ``name`` (command line, NPZ, JSON)."""
    if not isinstance(cls.name, str) or not cls.name:
        raise TypeError(f"{cls.__name__}.name must be a non-empty string")
    if cls.name in FIELDS and FIELDS[cls.name] is not cls:
        raise ValueError(f"a growth field named {cls.name!r} is registered already ({FIELDS[cls.name].__name__})")
    FIELDS[cls.name] = cls
    return cls


@dataclasses.dataclass(frozen=True)
class GrowthField(abc.ABC):
    """Base class of the growth fields (see the module docstring); subclasses are frozen dataclasses.

    Subclasses add their parameters as fields and implement :meth:`_check`, :meth:`_phi`, :meth:`_dphi_dr`; the
    keyword-only field ``r_out`` (``None``: not placed on a disk yet) is this class's.  The public methods
    validate their arguments and require the field to be placed on a disk.
    """

    r_out: float | None = dataclasses.field(default=None, kw_only=True)

    #: registry key (command line ``--growth``, NPZ ``growth``)
    name: ClassVar[str] = ""
    #: True when the growth is the body force ``lam phi'(r)`` on the disk ``[0, r_out]``; False for a scene whose
    #: growth is a boundary condition on an inner wall (:class:`~.inclusion.Inclusion`: no body force)
    has_source: ClassVar[bool] = True
    #: False for a field no material responds to coherently (:class:`~.uniform.Uniform`: no gradient, ``d = 0``):
    #: its data have no model to fit, only a profile (a sweep's "fit" of such a run is its profile)
    coherent_response: ClassVar[bool] = True

    def __post_init__(self):
        if self.r_out is not None:
            r_out = validate.positive("r_out", self.r_out)
            object.__setattr__(self, "r_out", r_out)
            self._check(r_out)

    # --- to implement ---------------------------------------------------------------------------------------
    @abc.abstractmethod
    def _check(self, r_out: float) -> None:
        """Raise ``ValueError`` naming the parameter if the field is not valid on a disk of radius ``r_out``."""

    @abc.abstractmethod
    def _phi(self, r: np.ndarray, r_out: float) -> np.ndarray:
        """``phi`` at the float array ``r`` on a disk of radius ``r_out`` (both already valid)."""

    @abc.abstractmethod
    def _dphi_dr(self, r: np.ndarray, r_out: float) -> np.ndarray:
        """``dphi/dr`` at the float array ``r`` on a disk of radius ``r_out`` (both already valid)."""

    # --- the interface ---------------------------------------------------------------------------------------
    @property
    def inner_radius(self) -> float:
        """Inner edge of the scene's domain ``[inner_radius, r_out]``: 0 for a field on the whole disk."""
        return 0.0

    def on_disk(self, r_out: float) -> GrowthField:
        """This field placed on a disk of radius ``r_out`` (checked; the same object if it is placed there)."""
        r_out = validate.positive("r_out", r_out)
        placed = self.r_out
        if placed is not None:
            if placed != r_out:
                raise ValueError(f"r_out={r_out!r} differs from the r_out={placed!r} the growth field "
                                 f"{self.describe()} is placed on")
            return self
        return dataclasses.replace(self, r_out=r_out)

    def _placed(self) -> float:
        r_out = self.r_out
        if r_out is None:
            raise ValueError(f"the growth field {self.describe()} is not placed on a disk: give r_out "
                             "(field.on_disk(r_out), a Scene, or r_out= of the solver)")
        return r_out

    def phi(self, r) -> np.ndarray:
        """Area factor ``phi(r)`` (dimensionless), shaped like ``r`` (distance from the disk centre)."""
        return self._phi(validate.real_array("r", r), self._placed())

    def dphi_dr(self, r) -> np.ndarray:
        """``dphi/dr`` (1/length), shaped like ``r``: the body force of the equilibrium equation is ``lam`` times it."""
        return self._dphi_dr(validate.real_array("r", r), self._placed())

    def params(self) -> dict[str, Any]:
        """The field's own parameters (not ``r_out``), by name: what the NPZ, the JSON and the CLI record."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "r_out"}

    def __repr__(self) -> str:
        args = [f"{k}={v!r}" for k, v in self.params().items()]
        if self.r_out is not None:
            args.append(f"r_out={self.r_out!r}")
        return f"{type(self).__name__}({', '.join(args)})"

    def describe(self) -> str:
        """``name(p1=v1, ...)``: one line for messages and tables."""
        args = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in self.params().items())
        return f"{self.name}({args})"

    def to_dict(self) -> dict[str, Any]:
        """``{"name": ..., **params}`` (JSON-ready; ``r_out`` is the scene's, not recorded here)."""
        return {"name": self.name, **self.params()}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True)


def field_from_dict(doc: dict[str, Any], r_out: float | None = None) -> GrowthField:
    """The field ``doc`` describes (``{"name": "gaussian", "amplitude": 0.01, "width": 20.0}``), placed on
    ``r_out`` if given; ``ValueError`` naming what is wrong."""
    if not isinstance(doc, dict) or "name" not in doc:
        raise ValueError(f"growth field {doc!r} is not a mapping with a 'name'")
    name = doc["name"]
    if name not in FIELDS:
        raise ValueError(f"growth={name!r} is not one of {', '.join(sorted(FIELDS))}")
    cls = FIELDS[name]
    allowed = {f.name for f in dataclasses.fields(cls)} - {"r_out"}
    params = {k: v for k, v in doc.items() if k != "name"}
    unknown = sorted(set(params) - allowed)
    if unknown:
        raise ValueError(f"growth={name!r} has no parameter {', '.join(unknown)} (it has {', '.join(sorted(allowed))})")
    try:
        field = cls(**params)
    except TypeError as exc:
        raise ValueError(f"growth={name!r}: {exc}") from None
    return field if r_out is None else field.on_disk(r_out)


def field_from_json(text: str, r_out: float | None = None) -> GrowthField:
    """Inverse of :meth:`GrowthField.to_json`."""
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"growth field {text!r} is not JSON ({exc.msg})") from None
    return field_from_dict(doc, r_out)
