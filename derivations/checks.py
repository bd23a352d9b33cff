"""Checks, errata and results: the records every derivation step returns.

A derivation step is a function ``derive() -> Step``.  It does its algebra
with exact rationals and records

* :class:`Check` -- one verified statement: symbolic (an expression that
  reduces *exactly* to zero with targeted ``cancel``/``expand``/``trigsimp``)
  or numeric (mpmath at ``NUMERIC_DPS`` digits at seeded random admissible
  points, relative tolerance ``NUMERIC_RTOL``);
* :class:`Erratum` -- a statement of the paper (1-based line of the seed
  source) that the derivation contradicts ("error") or leaves undetermined
  ("ambiguity"), with the correct statement and the evidence (check names);
* ``results`` -- named sympy expressions (exported as ``srepr``).

Nothing is skipped silently: a check whose evaluation raises is recorded as
failed with the exception text.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import mpmath
import numpy as np
import sympy as sp

#: working precision of every numeric check (decimal digits)
NUMERIC_DPS = 40
#: relative tolerance of numeric checks: 10 digits of margin below NUMERIC_DPS,
#: i.e. agreement to >= 30 significant digits
NUMERIC_RTOL = mpmath.mpf(10) ** -30
#: seed of the random admissible points of every numeric check
DEFAULT_SEED = 20261213


@dataclass(frozen=True)
class Check:
    """One verified statement."""

    name: str
    passed: bool
    method: str  # "symbolic" or "numeric"
    seconds: float
    detail: str = ""


@dataclass(frozen=True)
class Erratum:
    """A statement of the paper that the derivation contradicts or leaves open.

    ``anchor`` is a verbatim fragment of the seed source line ``line``; a test
    checks that it stands there.
    """

    line: int
    paper: str
    correct: str
    evidence: str
    kind: str  # "error" or "ambiguity"
    anchor: str

    def __post_init__(self):
        if self.kind not in ("error", "ambiguity"):
            raise ValueError(f"kind={self.kind!r} is not one of 'error', 'ambiguity'")


@dataclass
class Step:
    """What one derivation step produced."""

    name: str
    checks: list[Check] = field(default_factory=list)
    errata: list[Erratum] = field(default_factory=list)
    results: dict[str, sp.Expr] = field(default_factory=dict)
    seconds: float = 0.0

    # -- recording -----------------------------------------------------------
    def symbolic_zero(
        self, name: str, build: Callable[[], sp.Expr], reduce: Callable[[sp.Expr], sp.Expr] = sp.cancel
    ) -> bool:
        """Record that ``reduce(build())`` is exactly zero (``build`` may return a Matrix)."""
        start = time.perf_counter()
        try:
            expr = build()
            if isinstance(expr, sp.MatrixBase):
                residual = expr.applyfunc(reduce)
                ok = all(e == 0 for e in residual)
            else:
                residual = reduce(expr)
                ok = residual == 0
            detail = "" if ok else f"residual {sp.sstr(residual)[:200]}"
        except Exception as exc:  # recorded, never swallowed
            ok, detail = False, f"{type(exc).__name__}: {exc}"
        self.checks.append(Check(name, bool(ok), "symbolic", time.perf_counter() - start, detail))
        return bool(ok)

    def symbolic_true(self, name: str, build: Callable[[], bool], detail: str = "") -> bool:
        """Record an exact structural statement (a boolean computed symbolically)."""
        start = time.perf_counter()
        try:
            ok = bool(build())
        except Exception as exc:
            ok, detail = False, f"{type(exc).__name__}: {exc}"
        self.checks.append(Check(name, ok, "symbolic", time.perf_counter() - start, detail if not ok else ""))
        return ok

    def numeric_close(
        self,
        name: str,
        lhs: Callable[..., object],
        rhs: Callable[..., object],
        points: Iterable[tuple],
        rtol=NUMERIC_RTOL,
        expect_equal: bool = True,
    ) -> bool:
        """Record that ``lhs(*p) == rhs(*p)`` to ``rtol`` (relative, mpmath) at every point.

        With ``expect_equal=False`` the check passes when they *differ* by more
        than ``rtol`` at every point (used as evidence for an erratum).
        """
        start = time.perf_counter()
        worst, detail = mpmath.mpf(0), ""
        try:
            with mpmath.workdps(NUMERIC_DPS):
                ok = True
                for p in points:
                    a, b = _as_list(lhs(*p)), _as_list(rhs(*p))
                    scale = max(max((abs(x) for x in a + b), default=1), mpmath.mpf(10) ** -NUMERIC_DPS)
                    err = max(abs(x - y) for x, y in zip(a, b)) / scale
                    worst = max(worst, err)
                    if (err <= rtol) != expect_equal:
                        ok = False
                        detail = f"at {tuple(mpmath.nstr(x, 8) for x in p)}: relative difference {mpmath.nstr(err, 3)}"
                        break
                if ok:
                    detail = f"max relative difference {mpmath.nstr(worst, 3)} (tolerance {mpmath.nstr(rtol, 3)})"
        except Exception as exc:
            ok, detail = False, f"{type(exc).__name__}: {exc}"
        self.checks.append(Check(name, bool(ok), "numeric", time.perf_counter() - start, detail))
        return bool(ok)

    def erratum(self, **kwargs) -> None:
        self.errata.append(Erratum(**kwargs))


def _as_list(value) -> list:
    if isinstance(value, (list, tuple)):
        return [mpmath.mpmathify(v) for v in value]
    if isinstance(value, mpmath.matrix):
        return [value[i] for i in range(value.rows * value.cols)]
    return [mpmath.mpmathify(value)]


def random_points(n: int, ranges: dict[str, tuple[float, float]], seed: int = DEFAULT_SEED) -> list[tuple]:
    """``n`` points drawn uniformly from ``ranges`` (an ordered name -> (low, high) map).

    The random draws are doubles; they are converted to exact binary mpf
    values, so a point is the same number at every precision.
    """
    rng = np.random.default_rng(seed)
    lows = np.array([lo for lo, _ in ranges.values()])
    highs = np.array([hi for _, hi in ranges.values()])
    draws = rng.uniform(lows, highs, size=(n, len(ranges)))
    return [tuple(mpmath.mpf(float(x)) for x in row) for row in draws]


def run_step(name: str, body: Callable[[Step], None]) -> Step:
    """Run ``body(step)`` and time it; an exception becomes a failed check, not a crash."""
    step = Step(name)
    start = time.perf_counter()
    try:
        body(step)
    except Exception as exc:
        step.checks.append(
            Check(f"{name}: derivation completed", False, "symbolic", 0.0, f"{type(exc).__name__}: {exc}")
        )
    step.seconds = time.perf_counter() - start
    return step
