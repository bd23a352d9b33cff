"""The resumable state of one run and its checkpoint file.

Every ``checkpoint_interval`` seconds of wall time and at every phase boundary
:func:`oddgrowth.numerics.md.protocol.simulate` writes the complete
:class:`RunState` (atomically) to the checkpoint file: phase, compression
history, the last relaxed packing and the relaxer's full state including its
neighbour list.  Every step is a deterministic function of that state (no
random numbers after placement, and the neighbour list fixes the order of every
force sum), so a run resumed from any checkpoint ends bitwise identical to an
uninterrupted run.  The checkpoint is removed after the output is written.

**Validation on load** (:func:`load_checkpoint`): the format version
(:data:`CHECKPOINT_VERSION`), the parameters (all but ``max_iterations``), the
SHA-256 of the initial file's content, the phase, and the shape of every array
are checked; a file that is not a checkpoint (empty, truncated, another NPZ,
garbage) or belongs to another run raises :class:`CheckpointError` (a
``ValueError``) naming the file and what is wrong.
"""

from __future__ import annotations

import os
import zipfile

import numpy as np

from .output import write_npz_atomic
from .parameters import SimulationParameters
from .run_state import CHECKPOINT_VERSION, RunState  # defined in .run_state, imported from here as before

__all__ = ["CHECKPOINT_SUFFIX", "CHECKPOINT_VERSION", "LAMMPS_PROGRESS_SUFFIX", "PHASES", "CheckpointError", "RunState",
           "check_not_reserved", "default_checkpoint_path", "is_checkpoint", "lammps_progress_path", "load_checkpoint",
           "save_checkpoint"]

#: A run writing ``OUT`` keeps its checkpoint in ``OUT + CHECKPOINT_SUFFIX`` ...
CHECKPOINT_SUFFIX = ".checkpoint.npz"
#: ... and the LAMMPS engine the relaxation in progress in ``OUT + CHECKPOINT_SUFFIX + LAMMPS_PROGRESS_SUFFIX``.
LAMMPS_PROGRESS_SUFFIX = ".lammps.npz"

#: The phases of a run, in order ("initial_relax" replaces "compress" when starting from a file).
PHASES = ("place", "initial_relax", "compress", "grow", "relax")


def lammps_progress_path(checkpoint) -> str:
    """Where the LAMMPS engine keeps the state of the relaxation in progress: ``checkpoint + ".lammps.npz"``.

    Examples
    --------
    >>> lammps_progress_path("run.npz.checkpoint.npz")
    'run.npz.checkpoint.npz.lammps.npz'
    """
    return os.fspath(checkpoint) + LAMMPS_PROGRESS_SUFFIX


def default_checkpoint_path(out) -> str:
    """``out + ".checkpoint.npz"``.

    Examples
    --------
    >>> default_checkpoint_path("run.npz")
    'run.npz.checkpoint.npz'
    """
    return os.fspath(out) + CHECKPOINT_SUFFIX


def is_checkpoint(path) -> bool:
    """True if ``path`` is an NPZ holding a checkpoint (its ``ckpt_format_version``); False for anything else.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "x.npz")
    >>> np.savez(path, ckpt_format_version=np.int64(CHECKPOINT_VERSION))
    >>> is_checkpoint(path), is_checkpoint(path + ".missing")
    (True, False)
    """
    try:
        with zipfile.ZipFile(os.fspath(path)) as archive:
            return "ckpt_format_version.npy" in archive.namelist()
    except (OSError, zipfile.BadZipFile, ValueError):
        return False


def check_not_reserved(path, *, what: str = "out") -> None:
    """Refuse an output ``path`` that would replace a run's checkpoint: ``ValueError`` starting with ``what``.

    Names ending in :data:`CHECKPOINT_SUFFIX` (or a LAMMPS progress file's suffix) are reserved for
    checkpoints, whatever they hold now, and an existing file that is a checkpoint (:func:`is_checkpoint`) is
    refused under any name: writing there would destroy another run's means to resume.

    Examples
    --------
    >>> check_not_reserved("run.npz")
    >>> check_not_reserved("other.npz.checkpoint.npz")
    Traceback (most recent call last):
    ...
    ValueError: out='other.npz.checkpoint.npz': names ending in '.checkpoint.npz' are reserved for checkpoints ...
    """
    name = os.fspath(path)
    for suffix in (CHECKPOINT_SUFFIX + LAMMPS_PROGRESS_SUFFIX, CHECKPOINT_SUFFIX):
        if name.lower().endswith(suffix):
            raise ValueError(f"{what}={name!r}: names ending in {suffix!r} are reserved for checkpoints (a run "
                             f"writing OUT keeps OUT{suffix}); writing there could replace another run's: give "
                             "another file name")
    if os.path.isfile(name) and is_checkpoint(name):
        raise ValueError(f"{what}={name!r}: is the checkpoint of a run (it holds ckpt_format_version); it would be "
                         "overwritten (give another file name)")


def save_checkpoint(path, state: RunState) -> None:
    """Write ``state`` to ``path`` atomically."""
    write_npz_atomic(path, state.to_arrays())


class CheckpointError(ValueError):
    """A checkpoint that cannot be resumed: not a checkpoint, damaged, or written by another run."""


def _check_shapes(path: str, state: RunState, n: int) -> None:
    def expect(what, array, shape):
        if array is None or np.shape(array) != shape:
            raise CheckpointError(f"checkpoint {path!r}: {what} has shape {np.shape(array)}, expected {shape}")

    if state.phase not in PHASES:
        raise CheckpointError(f"checkpoint {path!r}: unknown phase {state.phase!r} (expected one of {list(PHASES)})")
    if state.phase != "place":
        expect("positions", state.positions, (n, 2))
        expect("radii", state.radii, (n,))
    expect("center", state.center, (2,))
    for side, anchor in state.anchors.items():
        expect(f"{side} anchor positions", anchor["positions"], (n, 2))
    for key in ("positions_before", "radii_after", "growth_factors"):
        if key in state.before:
            expect(key, state.before[key], (n, 2) if key == "positions_before" else (n,))
    if state.phase in ("grow", "relax") and "positions_before" not in state.before:
        raise CheckpointError(f"checkpoint {path!r}: phase {state.phase!r} without the packing before growth")
    if state.phase == "relax" and "radii_after" not in state.before:
        raise CheckpointError(f"checkpoint {path!r}: phase 'relax' without the grown radii")
    if state.compression is not None:
        c = state.compression
        if not len(c.phis) == len(c.pressures) == len(c.iterations) == len(c.tight):
            raise CheckpointError(f"checkpoint {path!r}: compression history arrays differ in length")
    rs = state.relax_state
    if rs is not None:
        expect("relaxer positions", rs.positions, (n, 2))
        nlist = rs.nlist
        expect("neighbour-list reference positions", nlist.reference_positions, (n, 2))
        if nlist.i.shape != nlist.j.shape or (nlist.i.size and not (nlist.i.min() >= 0 and nlist.j.max() < n)):
            raise CheckpointError(f"checkpoint {path!r}: neighbour list does not fit {n} disks")


def load_checkpoint(path, params: SimulationParameters, initial_sha256: str = "") -> RunState:
    """Read and validate the checkpoint ``path`` of a run with ``params`` (and initial file hash).

    Raises
    ------
    CheckpointError
        One line naming the file: unreadable, another format version, another run's parameters or
        initial file, unknown phase, or arrays of the wrong shape.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "bad.checkpoint.npz")
    >>> np.savez(path, x=np.arange(3))
    >>> load_checkpoint(path, SimulationParameters(N=10, pressure=1.0))
    Traceback (most recent call last):
    ...
    oddgrowth...CheckpointError: checkpoint '...': not an oddgrowth checkpoint (it has no format version)
    """
    path = os.fspath(path)
    try:
        with np.load(path, allow_pickle=False) as a:
            if not isinstance(a, np.lib.npyio.NpzFile):
                raise CheckpointError(f"checkpoint {path!r}: not an NPZ file")
            if "ckpt_format_version" not in a.files:
                raise CheckpointError(f"checkpoint {path!r}: not an oddgrowth checkpoint (it has no format version)")
            version = int(a["ckpt_format_version"])
            if version != CHECKPOINT_VERSION:
                raise CheckpointError(f"checkpoint {path!r}: format version {version}, this oddgrowth reads "
                                      f"{CHECKPOINT_VERSION}; delete it or start without resume")
            # the initial file first: parameters can follow from it (FIRE's step without a target pressure)
            saved_hash = str(a["ckpt_initial_sha256"])
            if saved_hash != initial_sha256:
                raise CheckpointError(f"checkpoint {path!r} was written for another initial file "
                                      "(content hash differs)" if saved_hash and initial_sha256 else
                                      f"checkpoint {path!r} was written {'with' if saved_hash else 'without'} "
                                      "an initial file; this run is " + ("without" if saved_hash else "with") + " one")
            saved = SimulationParameters.from_json(str(a["ckpt_parameters_json"]))
            if saved.resume_key() != params.resume_key():
                diff = sorted(k for k, v in params.resume_key().items() if saved.resume_key()[k] != v)
                raise CheckpointError(f"checkpoint {path!r} was written with different parameters ({', '.join(diff)})")
            state = RunState.from_arrays(a, params)
    except CheckpointError:
        raise
    except FileNotFoundError:
        raise CheckpointError(f"checkpoint {path!r}: no such file") from None
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError, IndexError, TypeError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise CheckpointError(f"checkpoint {path!r}: damaged or not an oddgrowth checkpoint ({reason})") from None
    _check_shapes(path, state, params.N)
    return state
