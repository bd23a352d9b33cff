"""The HOOMD-blue GSD reader: two frames of one trajectory, or a frame of each of two files (before, after growth).

GSD is HOOMD-blue's binary trajectory format, read with the ``gsd`` package (an optional extra:
``pip install 'oddgrowth[gsd]'``; without it a GSD input is refused with one line saying so).  Only the
chunks the reader needs are read, through ``gsd.fl`` (the file layer): ``particles/N``, ``particles/position``,
``particles/image``, ``particles/diameter``, ``configuration/box``.  A chunk a frame does not hold is taken from
frame 0, and one frame 0 does not hold either has the schema's default value, as ``gsd.hoomd`` reads them: HOOMD
writes constant quantities once, and none whose values are all the default (positions 0, images 0, diameters 1,
box ``[1, 1, 1, 0, 0, 0]``).  So a file without ``particles/diameter`` has grains of diameter 1 (HOOMD's
default, the usual length unit ``sigma = 1``); the data say so in a warning, since a simulation may have left
the diameters at their default whatever its grains' size.
"""

from __future__ import annotations

import contextlib

import numpy as np

from ..displacement import DisplacementData
from ._checks import MAX_COORDINATE, MAX_PARTICLES, _check_radii
from ._errors import _fail, _frame_choice, _name, _one_line
from ._source import GSD_MAGIC, GSD_SUFFIXES, _open_regular

__all__ = ["DEFAULT_DIAMETER", "GSD_MAGIC", "GSD_SUFFIXES", "MISSING_EXTRA", "read_gsd"]
#: The one line of a GSD input when the ``gsd`` package is missing.
MISSING_EXTRA = "reading HOOMD GSD files needs the gsd package: pip install 'oddgrowth[gsd]' (or pip install gsd)"
#: The schema of HOOMD's GSD files (``gsd.fl.GSDFile.schema``).
HOOMD_SCHEMA = "hoomd"


def read_gsd(before, after=None, *, frame=None, frames=None) -> DisplacementData:
    """Read two frames of a HOOMD GSD trajectory, or one frame of each of two GSD files.

    HOOMD writes the particles of every frame in the order of their tags, so the particles of the two frames
    are matched by their order (both frames must hold the same number; ``ids`` is None).  Positions are
    unwrapped with ``particles/image`` (``x + i_x L_x + i_y xy L_y + ...``: a displacement across a periodic
    boundary is then right); ``z`` is ignored.  ``particles/diameter`` gives the grains' radii (half of it:
    ``meta["radii_before"]``, ``meta["radii_after"]``, finite and > 0; HOOMD's default 1 when the file holds no
    diameters, with a warning: module docstring), from which the fit takes the grain diameter.  ``center`` is the
    box centre, which is the origin in HOOMD (its box spans ``[-L/2, L/2)``).  Particle counts must be within
    1 ... :data:`~oddgrowth.analysis.data.readers.MAX_PARTICLES`, positions and the box finite (box lengths
    ``L_x, L_y > 0``) and within :data:`~oddgrowth.analysis.data.displacement.MAX_COORDINATE`.

    Parameters
    ----------
    before, after : path
        The file of the state before growth, and of the state after (``after=None``: both frames from ``before``).
    frame : int, optional
        With ``after``: the frame index (0-based, negative from the end) used in each file; default the last.
    frames : pair of int, optional
        Frame indices ``(A, B)`` for before and after; without ``after`` both index ``before``, and may be left out
        when the file holds exactly two frames (then ``(0, 1)``).

    Raises
    ------
    ValueError
        One line starting with the file name: the ``gsd`` package missing (:data:`MISSING_EXTRA`), a file that is
        not a readable HOOMD GSD file, a frame out of range, counts, shapes or values beyond the checks above.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> import gsd.hoomd
    >>> path = os.path.join(tempfile.mkdtemp(), "run.gsd")
    >>> with gsd.hoomd.open(path, "w") as trajectory:
    ...     for dy in (0.0, 0.5):
    ...         f = gsd.hoomd.Frame()
    ...         f.particles.N, f.particles.types = 2, ["A"]
    ...         f.particles.position = np.array([[1.0, 1.0 + dy, 0.0], [-1.0, 0.0, 0.0]], dtype=np.float32)
    ...         f.particles.diameter = np.array([1.0, 1.2], dtype=np.float32)
    ...         f.configuration.box = [8, 8, 0, 0, 0, 0]
    ...         trajectory.append(f)
    >>> data = read_gsd(path)
    >>> (data.positions_after - data.positions_before).tolist(), data.meta["radii_before"].tolist()
    ([[0.0, 0.5], [0.0, 0.0]], [0.5, 0.6000000238418579])
    """
    source_before = _name(before)
    if after is None:
        with _opened(source_before, before) as f:
            count = _frame_count(source_before, f)
            first, second, labels = _frame_choice(source_before, frame, frames, one_file=True, count=lambda: count)
            read_before = _read_frame(source_before, f, _pick(source_before, count, first, labels[0]))
            read_after = _read_frame(source_before, f, _pick(source_before, count, second, labels[1]))
        source = source_before
    else:
        source_after = _name(after)
        first, second, labels = _frame_choice(source_before, frame, frames, one_file=False)
        with _opened(source_before, before) as f:
            read_before = _read_frame(source_before, f, _pick(source_before, _frame_count(source_before, f), first,
                                                              labels[0]))
        with _opened(source_after, after) as f:
            read_after = _read_frame(source_after, f, _pick(source_after, _frame_count(source_after, f), second,
                                                            labels[1]))
        source = f"{source_before} + {source_after}"
    if read_before["xy"].shape[0] != read_after["xy"].shape[0]:
        _fail(source, f"different particle counts ({read_before['xy'].shape[0]} before, {read_after['xy'].shape[0]} "
                      "after); a GSD file's particles are matched by their order, so both frames must hold the same")
    meta = {"format": "gsd", "frame_before": read_before["index"], "frame_after": read_after["index"],
            "frames_before": read_before["count"], "frames_after": read_after["count"],
            "box_before": read_before["box"].tolist(), "box_after": read_after["box"].tolist(),
            "coordinates_before": read_before["coordinates"], "coordinates_after": read_after["coordinates"],
            "matched_by": "order"}
    meta.update(radii_before=read_before["radii"], radii_after=read_after["radii"],
                diameter_source="the schema's default 1 (the file holds no particles/diameter)"
                if read_before["default_diameter"] else "particles/diameter")
    warnings: tuple[str, ...] = ()
    if read_before["default_diameter"]:
        warnings = (f"{source}: the file holds no particles/diameter, so the grains have HOOMD's default diameter "
                    f"{DEFAULT_DIAMETER:g} (the grain size of the fit's units); if that is not their size, the "
                    "screening length in grain diameters is not either",)
    return DisplacementData(source=source, positions_before=read_before["xy"], positions_after=read_after["xy"],
                            center=np.zeros(2), meta=meta, warnings=warnings)


def _file_layer(source):
    """``gsd.fl``, or the one line naming the extra when the package is missing."""
    try:
        import gsd.fl
    except ImportError:
        _fail(source, MISSING_EXTRA)
    return gsd.fl


@contextlib.contextmanager
def _opened(source, path):
    """``path`` opened with ``gsd.fl`` (a regular file only; a file of another schema, or not GSD, fails)."""
    fl = _file_layer(source)
    _open_regular(path).close()  # a FIFO, device or directory is refused from its mode, never opened by gsd
    try:
        f = fl.open(name=path, mode="r")
    except Exception as exc:  # gsd raises RuntimeError, OSError, ValueError for what is not a valid GSD file
        _fail(source, f"not a readable GSD file ({type(exc).__name__}: {_one_line(exc)})")
    try:
        try:
            schema = f.schema
        except Exception as exc:  # a damaged header (gsd: UnicodeDecodeError of its name)
            _fail(source, f"not a readable GSD file ({type(exc).__name__}: {_one_line(exc)})")
        if schema != HOOMD_SCHEMA:
            _fail(source, f"a GSD file of the schema {schema!r}, not HOOMD's ({HOOMD_SCHEMA!r})")
        yield f
    finally:
        f.close()


def _frame_count(source, f) -> int:
    try:
        count = int(f.nframes)
    except Exception as exc:
        _fail(source, f"not a readable GSD file ({type(exc).__name__}: {_one_line(exc)})")
    if count == 0:
        _fail(source, "the GSD file has no frame")
    return count


def _pick(source, count, index, what) -> int:
    if not -count <= index < count:
        _fail(source, f"{what}={index} is out of range: the file has {count} frame{'s' if count != 1 else ''} "
                      f"(valid {-count} ... {count - 1})")
    return index % count


#: HOOMD's default particle diameter (the schema's ``particles/diameter`` default, as ``gsd.hoomd`` reads it): what a
#: file that holds no diameters means; gsd.hoomd writes none when every diameter is this.
DEFAULT_DIAMETER = 1.0


def _chunk(source, f, index, name):
    """The chunk ``name`` of frame ``index``, else of frame 0 (HOOMD writes constant data once), else None (the
    caller takes the schema's default)."""
    for k in dict.fromkeys((index, 0)):
        try:
            if f.chunk_exists(frame=k, name=name):
                return np.asarray(f.read_chunk(frame=k, name=name))
        except Exception as exc:  # a damaged chunk: gsd raises RuntimeError, OSError, ValueError
            _fail(source, f"frame {index}: cannot read {name} ({type(exc).__name__}: {_one_line(exc)})")
    return None


def _as_float(values) -> np.ndarray:
    """``values`` as float64; a signalling NaN of a float32 chunk becomes a NaN quietly (and is refused by the
    finiteness checks), instead of raising numpy's "invalid value" warning in the cast."""
    with np.errstate(invalid="ignore", over="ignore"):
        return np.asarray(values).astype(float)


def _read_frame(source, f, index) -> dict:
    """The positions ``[n, 2]`` (unwrapped), radii (or None), box of frame ``index``, checked."""
    where = f"frame {index}"
    count = _chunk(source, f, index, "particles/N")
    if count is None or count.size != 1 or count.dtype.kind not in "iu":
        _fail(source, f"{where}: no particle count (particles/N)")
    n = int(count.reshape(-1)[0])
    if not 1 <= n <= MAX_PARTICLES:
        _fail(source, f"{where}: particles/N = {n} is outside 1 ... {MAX_PARTICLES}")
    box = _chunk(source, f, index, "configuration/box")
    box = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]) if box is None else _as_float(box).reshape(-1)
    if box.size != 6 or not np.all(np.isfinite(box)) or not (box[0] > 0 and box[1] > 0) \
            or np.max(np.abs(box)) > MAX_COORDINATE:
        _fail(source, f"{where}: configuration/box = {box.tolist()} must be 6 finite numbers Lx Ly Lz xy xz yz with "
                      f"Lx, Ly > 0 and at most {MAX_COORDINATE:g} in magnitude")
    position = _chunk(source, f, index, "particles/position")
    if position is None:  # the schema's default: every particle at the origin
        position = np.zeros((n, 3))
    if position.shape != (n, 3) or position.dtype.kind != "f":
        _fail(source, f"{where}: particles/position has shape {position.shape} and dtype {position.dtype}, "
                      f"expected [{n}, 3] floats")
    xyz = _as_float(position)
    image = _chunk(source, f, index, "particles/image")
    coordinates = "position"
    if image is not None:
        if image.shape != (n, 3) or image.dtype.kind not in "iu":
            _fail(source, f"{where}: particles/image has shape {image.shape} and dtype {image.dtype}, expected "
                          f"[{n}, 3] integers")
        lx, ly, lz, xy, xz, yz = box
        shift = image.astype(float)
        with np.errstate(over="ignore", invalid="ignore"):  # beyond the limit: refused just below
            xyz[:, 0] += shift[:, 0] * lx + shift[:, 1] * xy * ly + shift[:, 2] * xz * lz
            xyz[:, 1] += shift[:, 1] * ly + shift[:, 2] * yz * lz
        coordinates = "position + image (unwrapped)"
    planar = xyz[:, :2]
    bad = np.flatnonzero(~np.all(np.isfinite(planar), axis=1))
    if bad.size:
        _fail(source, f"{where}: particle {int(bad[0])} has the position {planar[bad[0]].tolist()} (NaN or inf)")
    bad = np.flatnonzero(np.any(np.abs(planar) > MAX_COORDINATE, axis=1))
    if bad.size:
        _fail(source, f"{where}: particle {int(bad[0])} has a coordinate beyond the limit {MAX_COORDINATE:g}")
    diameter = _chunk(source, f, index, "particles/diameter")
    defaulted = diameter is None
    if defaulted:
        diameter = np.full(n, DEFAULT_DIAMETER)
    if diameter.shape != (n,) or diameter.dtype.kind not in "fiu":
        _fail(source, f"{where}: particles/diameter has shape {diameter.shape}, expected [{n}]")
    radii = 0.5 * _check_radii(source, f"{where}: particles/diameter (rows: particles)", _as_float(diameter))
    return {"index": index, "count": int(f.nframes), "xy": np.ascontiguousarray(planar), "radii": radii, "box": box,
            "coordinates": coordinates, "default_diameter": defaulted}
