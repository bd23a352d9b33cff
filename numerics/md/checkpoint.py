"""The resumable state of one run and its checkpoint file.

Every ``checkpoint_interval`` seconds of wall time and at every phase boundary
:func:`oddgrowth.numerics.md.protocol.simulate` writes the complete
:class:`RunState` (atomically) to the checkpoint file: phase, compression
history, the last relaxed packing and the relaxer's full state including its
neighbour list.  Every step is a deterministic function of that state (no
random numbers after placement, and the neighbour list fixes the order of every
force sum), so a run resumed from any checkpoint ends bitwise identical to an
uninterrupted run.  The checkpoint is removed after the output is written.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import packing, relax
from .output import write_npz_atomic
from .parameters import SimulationParameters

__all__ = ["PHASES", "RunState", "default_checkpoint_path", "load_checkpoint", "save_checkpoint"]

#: The phases of a run, in order ("initial_relax" replaces "compress" when starting from a file).
PHASES = ("place", "initial_relax", "compress", "grow", "relax")


def default_checkpoint_path(out) -> str:
    """``out + ".checkpoint.npz"``.

    Examples
    --------
    >>> default_checkpoint_path("run.npz")
    'run.npz.checkpoint.npz'
    """
    return os.fspath(out) + ".checkpoint.npz"


@dataclass
class RunState:
    """Mutable bookkeeping of one run (never global)."""

    params: SimulationParameters
    phase: str = "place"
    positions: np.ndarray | None = None  # last relaxed packing (centred frame)
    radii: np.ndarray | None = None
    container_radius: float = float("nan")
    center: np.ndarray = field(default_factory=lambda: np.zeros(2))
    current_phi: float = float("nan")
    compression: packing.CompressionState | None = None
    relax_state: Any = None
    iterations_compress: int = 0
    iterations_before: int = 0
    before: dict = field(default_factory=dict)
    wall_times: dict = field(default_factory=lambda: {"place": 0.0, "compress": 0.0, "grow": 0.0, "relax": 0.0})
    initial_file: str = ""

    def to_arrays(self) -> dict:
        out = {
            "ckpt_parameters_json": np.str_(self.params.to_json()),
            "ckpt_phase": np.str_(self.phase),
            "ckpt_positions": self.positions,
            "ckpt_radii": self.radii,
            "ckpt_container_radius": np.float64(self.container_radius),
            "ckpt_center": self.center,
            "ckpt_current_phi": np.float64(self.current_phi),
            "ckpt_iterations_compress": np.int64(self.iterations_compress),
            "ckpt_iterations_before": np.int64(self.iterations_before),
            "ckpt_wall_times_json": np.str_(json.dumps(self.wall_times)),
            "ckpt_before_json": np.str_(json.dumps({k: v for k, v in self.before.items() if np.ndim(v) == 0})),
            "ckpt_initial_file": np.str_(self.initial_file),
        }
        for k, v in self.before.items():
            if np.ndim(v) > 0:
                out["ckpt_before_" + k] = v
        if self.compression is not None:
            out.update(self.compression.to_arrays())
            out["compress_target"] = np.float64(self.compression.target)
        if self.relax_state is not None:
            out.update(self.relax_state.to_arrays())
        return out

    @classmethod
    def from_arrays(cls, a, params: SimulationParameters) -> RunState:
        state = cls(params)
        state.phase = str(a["ckpt_phase"])
        state.positions = np.array(a["ckpt_positions"], dtype=float)
        state.radii = np.array(a["ckpt_radii"], dtype=float)
        state.container_radius = float(a["ckpt_container_radius"])
        state.center = np.array(a["ckpt_center"], dtype=float)
        state.current_phi = float(a["ckpt_current_phi"])
        state.iterations_compress = int(a["ckpt_iterations_compress"])
        state.iterations_before = int(a["ckpt_iterations_before"])
        state.wall_times = json.loads(str(a["ckpt_wall_times_json"]))
        state.before = json.loads(str(a["ckpt_before_json"]))
        state.initial_file = str(a["ckpt_initial_file"])
        for k in a.files:
            if k.startswith("ckpt_before_") and k != "ckpt_before_json":
                state.before[k[len("ckpt_before_"):]] = np.array(a[k])
        if "compress_phis" in a.files:
            state.compression = packing.CompressionState(
                float(a["compress_target"]), params.pressure_rtol, params.bracket_step,
                [float(x) for x in a["compress_phis"]], [float(x) for x in a["compress_pressures"]])
        if "relax_kind" in a.files:
            state.relax_state = relax.state_from_arrays(a)
        return state


def save_checkpoint(path, state: RunState) -> None:
    """Write ``state`` to ``path`` atomically."""
    write_npz_atomic(path, state.to_arrays())


def load_checkpoint(path, params: SimulationParameters) -> RunState:
    """Read the checkpoint ``path`` of a run with ``params``; ``ValueError`` if it was written by another run."""
    path = os.fspath(path)
    with np.load(path, allow_pickle=False) as a:
        saved = SimulationParameters.from_json(str(a["ckpt_parameters_json"]))
        if saved.resume_key() != params.resume_key():
            diff = sorted(k for k, v in params.resume_key().items() if saved.resume_key()[k] != v)
            raise ValueError(f"checkpoint {path!r} was written with different parameters ({', '.join(diff)})")
        return RunState.from_arrays(a, params)
