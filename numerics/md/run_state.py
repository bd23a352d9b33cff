"""The mutable bookkeeping of one run, :class:`RunState`, and its checkpoint layout (:data:`CHECKPOINT_VERSION`).

Below both the checkpoint file (:mod:`.checkpoint`, which writes and validates it and re-exports
:class:`RunState`) and the output (:mod:`.output`, which reads a finished run's state): both import it, it
imports neither.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import packing, relax
from .parameters import SimulationParameters

__all__ = ["CHECKPOINT_VERSION", "RunState"]

#: Version of the checkpoint layout; a checkpoint of another version is refused.
CHECKPOINT_VERSION = 2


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
    initial_sha256: str = ""
    #: the relaxed packings closest to the target from below and from above during the compression:
    #: side -> {"positions", "container_radius", "phi", "pressure", "tight"}
    anchors: dict = field(default_factory=dict)

    def to_arrays(self) -> dict:
        out = {
            "ckpt_format_version": np.int64(CHECKPOINT_VERSION),
            "ckpt_initial_sha256": np.str_(self.initial_sha256),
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
        for side, anchor in self.anchors.items():
            out[f"ckpt_anchor_{side}_positions"] = anchor["positions"]
            out[f"ckpt_anchor_{side}_json"] = np.str_(json.dumps({k: v for k, v in anchor.items() if k != "positions"}))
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
        state.initial_sha256 = str(a["ckpt_initial_sha256"])
        for k in a.files:
            if k.startswith("ckpt_before_") and k != "ckpt_before_json":
                state.before[k[len("ckpt_before_"):]] = np.array(a[k])
        for side in ("below", "above"):
            if f"ckpt_anchor_{side}_json" in a.files:
                anchor = json.loads(str(a[f"ckpt_anchor_{side}_json"]))
                anchor["positions"] = np.array(a[f"ckpt_anchor_{side}_positions"], dtype=float)
                state.anchors[side] = anchor
        if "compress_phis" in a.files:
            state.compression = packing.CompressionState(
                float(a["compress_target"]), params.pressure_rtol, params.bracket_step,
                [float(x) for x in a["compress_phis"]], [float(x) for x in a["compress_pressures"]],
                [int(x) for x in a["compress_iterations"]],
                [bool(x) for x in a["compress_tight"]] if "compress_tight" in a.files else [], kn=params.Kn,
                first=params.first_packing_fraction)
        if "relax_kind" in a.files:
            state.relax_state = relax.state_from_arrays(a)
        return state
