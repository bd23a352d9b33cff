r"""The fit problem of any growth field: each sample its own field on its own disk, one material.

:class:`~oddgrowth.analysis.fit.problem.Problem` is the paper's sphere (``Sphere(R)``, amplitude 1) and stays the
fit of every sphere sample exactly as it was.  :class:`FieldProblem` is the same problem for samples grown by any
field with a body force (``Sample.growth``): the scaled sphere ``Sphere(R, amplitude)``, the Gaussian bump, a
field added later.  Samples are grouped by (field, ``r_out``, screening scale) as in ``Problem``; each group
has a model of its own:

``Sphere(R, E)``, leading source
    ``E`` times the paper's closed form (:class:`SphereGroup`: the generated formulas, analytic Jacobian): the
    response is linear in the field (paper App. C with source ``-E lam r/R^2``).
any other (the Gaussian bump, the scaled sphere's exact source)
    the spectral model of :mod:`~oddgrowth.analysis.fit.spectral` (:class:`SpectralGroup`: the registered
    evaluator's discretisation, exact Jacobian by implicit differentiation).

Both give the grid scans of :mod:`~oddgrowth.analysis.fit.search` their scalar responses (``sigma H(X; u)``, or its
spectral counterpart ``R(X; u)``), so the clamped wall is searched globally, branch by branch, for every field:
the homogeneous boundary problem, and so the resonances and the branch labels, do not depend on the source.  The
sliding wall is the scene model of :func:`~oddgrowth.numerics.bessel_solution.solve` (``growth=`` each
group's field), fitted locally from the clamped search as for the sphere
(:func:`~oddgrowth.analysis.fit.models.fit_scene`).

:func:`problems` chooses: the paper's sphere everywhere -> ``Problem`` (bit for bit what it was), else
``FieldProblem``.
"""

from __future__ import annotations

import math

import numpy as np

from ...numerics import _generated as gen
from ...numerics.bessel_branch import h_at
from ...numerics.modal import modal_coefficients, modal_derivatives
from ...theory.errors import ResonanceError
from ...theory.growth import GrowthField, Sphere
from .problem import Problem, central_jacobian, interpolated_response, response_on_grid
from .spectral import SpectralResponse

__all__ = ["FieldProblem", "SpectralGroup", "SphereGroup", "is_paper_sphere", "problems", "scene_fields"]


def is_paper_sphere(field: GrowthField | None) -> bool:
    """Whether ``field`` is the paper's sphere (``Sphere(R)`` at amplitude 1) or unset (the sphere of ``R``)."""
    if field is None:
        return True
    R = field.params().get("R")
    return R is not None and field.to_dict() == Sphere(R).to_dict()


def _resonance(conditions) -> ResonanceError:
    return ResonanceError("resonant parameters", mode="omega_m" if conditions[0] >= conditions[1] else "omega_p",
                          omega=math.nan, condition=max(conditions))


class SphereGroup:
    """``amplitude`` times the paper's closed form for the bins ``u`` of one group (scale ``sc``)."""

    source = "leading"

    def __init__(self, field: Sphere, u: np.ndarray, sc: float):
        self.R, self.r_out, self.amplitude = float(field.R), float(field.r_out), float(field.amplitude)
        self.u, self.sc = u, sc
        self.sigma = self.amplitude * self.r_out**3 / (2 * self.R**2)

    def response(self, X: np.ndarray, interpolated: bool) -> np.ndarray:
        return (interpolated_response if interpolated else response_on_grid)(self.u, X * self.sc) * self.sigma

    def response_at(self, X: float) -> np.ndarray:
        return h_at(self.u, complex(float(X) * self.sc)) * self.sigma

    def model(self, ke: float, ko: float, nu: float, jacobian: bool = False):
        sc, ri = self.sc, self.r_out
        trace, det, c_r, c_t = (float(v) for v in gen.screening_cartesian(sc * ke, sc * ko, nu))
        S = self.amplitude * float(gen.response_prefactor(nu, self.R, ri)) * ri**2
        if not jacobian:
            alpha, beta, _, conditions = modal_coefficients(self.u, trace, det)
            if alpha is None:
                raise _resonance(conditions)
            return S * (alpha + beta * c_r), S * beta * c_t
        derivs = modal_derivatives(self.u, trace, det)
        if derivs is None:
            return None
        alpha, beta, a_T, a_D, b_T, b_D = derivs
        J = np.array(gen.screening_cartesian_jacobian(sc * ke, sc * ko, nu), dtype=float)
        J[:, :2] *= sc
        dS = np.array([0.0, 0.0, self.amplitude * float(gen.response_prefactor_jacobian(nu, self.R, ri)) * ri**2])
        d_alpha = np.outer(J[0], a_T) + np.outer(J[1], a_D)
        d_beta = np.outer(J[0], b_T) + np.outer(J[1], b_D)
        J_r = (np.outer(dS, alpha + beta * c_r) + S * (d_alpha + d_beta * c_r + np.outer(J[2], beta))).T
        J_t = (np.outer(dS, beta * c_t) + S * (d_beta * c_t + np.outer(J[3], beta))).T
        return S * (alpha + beta * c_r), S * beta * c_t, J_r, J_t

    def elastic(self) -> np.ndarray:
        return self.amplitude * np.asarray(gen.elastic_displacement(self.u * self.r_out, 0.0, self.R, self.r_out),
                                           dtype=float)


class SpectralGroup:
    """The spectral clamped-wall model (:class:`~oddgrowth.analysis.fit.spectral.SpectralResponse`) of one group."""

    source = "exact"

    def __init__(self, field: GrowthField, u: np.ndarray, sc: float):
        self.r_out, self.u, self.sc = float(field.r_out), u, sc
        self.spectral = SpectralResponse.of_field(field, u)

    def response(self, X: np.ndarray, interpolated: bool) -> np.ndarray:
        return self.spectral.scalar(np.asarray(X) * self.sc)

    def response_at(self, X: float) -> np.ndarray:
        return self.spectral.scalar(np.array([float(X) * self.sc]))[0]

    def model(self, ke: float, ko: float, nu: float, jacobian: bool = False):
        sc = self.sc
        trace, det, _, _ = (float(v) for v in gen.screening_cartesian(sc * ke, sc * ko, nu))
        alpha, _, _, conditions = modal_coefficients(self.u[:1], trace, det)  # the wall's resonances (source-free)
        if alpha is None:
            raise _resonance(conditions)
        out = self.spectral.model(sc * ke, sc * ko, nu, jacobian=jacobian)
        if jacobian:
            d_r, d_t, J_r, J_t = out
            J_r[:, :2] *= sc
            J_t[:, :2] *= sc
            return d_r, d_t, J_r, J_t
        return out

    def elastic(self) -> np.ndarray:
        return self.spectral.elastic()


def scene_fields(samples, R=None, r_out=None) -> list[GrowthField]:
    """Each sample's growth field placed on its disk (``Sample.growth``, else the paper's sphere of ``R``)."""
    out = []
    for s in samples:
        ri = s.r_out if s.r_out is not None else r_out
        field = s.growth
        if field is None:
            Ri = s.R if s.R is not None else R
            if Ri is None or ri is None:
                raise ValueError(f"{s.name}: R and r_out are needed (give them to the sample or the fit)")
            field = Sphere(float(Ri))
        if ri is None:
            raise ValueError(f"{s.name}: r_out is needed (give it to the sample or the fit)")
        out.append(field.on_disk(float(ri)))
    return out


class FieldProblem(Problem):
    """:class:`~oddgrowth.analysis.fit.problem.Problem` for samples of any growth field with a body force.

    Parameters as ``Problem``'s; each sample's field is ``Sample.growth`` (else the sphere of ``R``).  The clamped
    wall (``closed_form``: the grid scans and the analytic or exact Jacobians apply) models each group by
    :class:`SphereGroup` (a sphere, leading source) or :class:`SpectralGroup` (any other field, or
    ``source="exact"``: a field without a closed-form leading part has only its exact source); the sliding wall
    by the registered evaluator (:meth:`_scene_model`, central-difference Jacobians).
    """

    def __init__(self, samples, R=None, r_out=None, *, wall: str = "clamped", source: str = "leading"):
        samples = list(samples)
        fields = scene_fields(samples, R, r_out)
        for s, f in zip(samples, fields):
            if not f.has_source:
                raise ValueError(f"{s.name}: the {f.name} field has no body force; it is fitted by its own problem "
                                 "(oddgrowth.analysis.fit.inclusion)")
        # Problem's bookkeeping (rows, weights, grain units, scales) with each sample's R only where it has one
        shadow = [_with_scene(s, f) for s, f in zip(samples, fields)]
        super().__init__(shadow, wall=wall, source=source)
        self.samples = samples
        self.fields = fields
        self.closed_form = wall == "clamped"
        first_R = fields[0].params().get("R") if fields else None
        self.R = float(first_R) if first_R is not None else math.nan
        groups: dict = {}
        for i, (f, sc) in enumerate(zip(fields, self.scales)):
            groups.setdefault((f.to_json(), float(f.r_out), sc), []).append(i)
        starts = np.concatenate([[0], np.cumsum(self.sizes)]).astype(int)
        self.groups: list = []
        self.group_models: list = []
        self._cols: list = []
        for (_, ri, sc), members in groups.items():
            u = np.concatenate([samples[i].r / ri for i in members])
            rows_r = np.concatenate([2 * starts[i] + np.arange(self.sizes[i]) for i in members]).astype(int)
            rows_t = np.concatenate([2 * starts[i] + self.sizes[i] + np.arange(self.sizes[i])
                                     for i in members]).astype(int)
            field = fields[members[0]]
            leading = source == "leading" and getattr(field, "leading_source", None) is not None
            group = SphereGroup(field, u, sc) if leading and isinstance(field, Sphere) else SpectralGroup(field, u, sc)
            self.groups.append((u, rows_r, rows_t, field, ri, sc))
            self.group_models.append(group)
            # the group's bins in rows_r order (the columns of scaled_response)
            self._cols.append(np.concatenate([starts[i] + np.arange(self.sizes[i]) for i in members]).astype(int))

    @property
    def sources(self) -> list[str]:
        """The source each group is modelled with on the clamped wall (``"leading"`` or ``"exact"``)."""
        return [g.source for g in self.group_models]

    def scaled_response(self, X: np.ndarray, *, interpolated: bool = False) -> np.ndarray:
        X = np.asarray(X)
        out = np.empty((X.size, self.u.size), dtype=complex if np.iscomplexobj(X) else float)
        for cols, group in zip(self._cols, self.group_models):
            out[:, cols] = group.response(X, interpolated)
        return out

    def response_at(self, X: float) -> np.ndarray:
        out = np.empty(self.u.size)
        for cols, group in zip(self._cols, self.group_models):
            out[cols] = group.response_at(X)
        return out

    def model(self, kappa_e_hat, kappa_o_hat, nu):
        if not self.closed_form:
            return self._scene_model(kappa_e_hat, kappa_o_hat, nu)[0]
        out = np.empty(self.n)
        for (_, rows_r, rows_t, *_), group in zip(self.groups, self.group_models):
            out[rows_r], out[rows_t] = group.model(float(kappa_e_hat), float(kappa_o_hat), float(nu))
        return out

    def model_jacobian(self, x):
        if not self.closed_form:
            return super().model_jacobian(x)
        ke, ko, nu = (float(v) for v in x)
        out = np.empty((self.n, 3))
        for (_, rows_r, rows_t, *_), group in zip(self.groups, self.group_models):
            parts = group.model(ke, ko, nu, jacobian=True)
            if parts is None:  # the sphere's confluent regime: as Problem does
                return central_jacobian(self.model, np.asarray(x, dtype=float))
            out[rows_r], out[rows_t] = parts[2], parts[3]
        return out

    def elastic_base(self) -> np.ndarray:
        if not self.closed_form:
            return self._scene_model(0.0, 0.0, 0.0)[0]
        base = np.zeros(self.n)
        for (_, rows_r, *_), group in zip(self.groups, self.group_models):
            base[rows_r] = group.elastic()
        return base

    def condition(self, x) -> float:
        if not self.closed_form:
            return super().condition(x)
        worst = 1.0
        for u, *_, sc in self.groups:
            trace, det, _, _ = (float(v) for v in gen.screening_cartesian(sc * x[0], sc * x[1], x[2]))
            _, _, _, conditions = modal_coefficients(u[:1], trace, det)
            worst = max(worst, *conditions)
        return float(worst) if math.isfinite(worst) else math.inf

    def _scene_model(self, kappa_e_hat, kappa_o_hat, nu):
        """``(model, condition)`` by the registered evaluator of each group's field (``wall``, ``source``)."""
        from ...numerics.bessel_solution import solve

        out = np.empty(self.n)
        condition = 1.0
        for u, rows_r, rows_t, field, ri, sc in self.groups:
            ke, ko = sc * float(kappa_e_hat), sc * float(kappa_o_hat)
            source = self.source if getattr(field, "leading_source", None) is not None else "exact"
            sol = solve(u * ri, kappa=math.hypot(ke, ko) / ri**2, theta=math.atan2(ko, ke), nu=float(nu),
                        growth=field, r_out=ri, wall=self.wall, source=source)
            out[rows_r], out[rows_t] = sol.d_r, sol.d_theta
            condition = max(condition, float(sol.condition))
        return out, condition

    def with_data(self, y: np.ndarray) -> FieldProblem:
        copy = object.__new__(FieldProblem)
        copy.__dict__.update(self.__dict__)
        copy.y = np.asarray(y, dtype=float)
        return copy

    def scene(self) -> dict:
        """What the fit result records of the fields: ``{"source", "growth": [field per sample], "model_by_field"}``
        (the model each field is fitted with on the clamped wall: ``"closed form x amplitude (leading source)"``
        or ``"spectral (exact source)"``)."""
        how = {"leading": "closed form x amplitude (leading source)", "exact": "spectral (exact source)"}
        return {"source": "leading" if all(m == "leading" for m in self.sources) else "exact",
                "growth": [f.to_dict() for f in self.fields],
                "model_by_field": {g[3].describe(): how[m.source] for g, m in zip(self.groups, self.group_models)}}


def _with_scene(sample, field: GrowthField):
    """``sample`` with an ``R`` and ``r_out`` that :class:`Problem` accepts (its bookkeeping only: the model of a
    :class:`FieldProblem` is the field's); the radii are checked against the field's domain here."""
    import dataclasses

    ri = float(field.r_out)
    if sample.r.size and (sample.r.min() < field.inner_radius or sample.r.max() > ri):
        raise ValueError(f"{sample.name}: bin radii must lie in [{field.inner_radius!r}, r_out={ri!r}]")
    R = field.params().get("R")
    return dataclasses.replace(sample, R=float(R) if R is not None else ri, r_out=ri, growth=None)


def problems(samples, R=None, r_out=None, *, wall: str = "clamped", source: str = "leading"):
    """``(search, problem)`` of a fit: the globally searched clamped-wall problem and the scene model.

    The paper's sphere in every sample: ``Problem`` as before (``search`` the clamped leading-source problem,
    ``problem`` the same or the ``wall``/``source`` scene model).  Any other field: :class:`FieldProblem`
    (``search`` clamped; ``problem`` the same for the clamped wall, the scene model for the sliding wall).
    """
    samples = list(samples)
    if all(is_paper_sphere(s.growth) for s in samples):
        plain = [s if s.growth is None else _sphere_sample(s) for s in samples]
        search = Problem(plain, R, r_out)
        problem = search if (wall, source) == ("clamped", "leading") else Problem(plain, R, r_out, wall=wall,
                                                                                   source=source)
        return search, problem
    search = FieldProblem(samples, R, r_out, source=source)
    problem = search if wall == "clamped" else FieldProblem(samples, R, r_out, wall=wall, source=source)
    return search, problem


def _sphere_sample(sample):
    """A sample of the paper's sphere given by its field: its ``R`` from the field (``Problem``'s form)."""
    import dataclasses

    R = float(sample.growth.params()["R"])
    if sample.R is not None and float(sample.R) != R:
        raise ValueError(f"{sample.name}: R={sample.R!r} differs from the R={R!r} of its growth field")
    return dataclasses.replace(sample, R=R, growth=None)
