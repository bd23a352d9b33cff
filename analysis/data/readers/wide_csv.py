"""The wide-CSV reader: one row per particle, columns ``x0, y0, x1, y1`` (before, after), optional ``id``."""

from __future__ import annotations

from ..displacement import DisplacementData
from ._checks import GRAIN_SIZE_COLUMNS, MAX_PARTICLES, _check_radii, _integer_ids
from ._errors import _fail, _name
from ._source import _read_text
from ._text import WIDE_COLUMNS, _csv_columns, _csv_header

__all__ = ["WIDE_COLUMNS", "WIDE_SIZE_COLUMNS", "read_wide_csv"]

#: Grain-size columns of a wide CSV: ``(column, meta key, factor to the radius)``, before growth first.  A plain
#: ``radius`` or ``diameter`` is the size before growth (the grain size the fit's units take).
WIDE_SIZE_COLUMNS = (("radius0", "radii_before", 1.0), ("diameter0", "radii_before", 0.5),
                     *((name, "radii_before", factor) for name, factor in GRAIN_SIZE_COLUMNS),
                     ("radius1", "radii_after", 1.0), ("diameter1", "radii_after", 0.5))


def read_wide_csv(path, *, _text=None) -> DisplacementData:
    """Read a CSV with a header and columns ``x0, y0, x1, y1`` (any order), optional ``id``.

    Header names are matched case-insensitively after stripping whitespace and quotes; a leading
    ``#`` on the header line (as :func:`numpy.savetxt` writes it) is ignored; other columns are
    ignored, except the grain sizes: ``radius0``/``diameter0`` (or ``radius``/``diameter``) before growth and
    ``radius1``/``diameter1`` after, read into ``meta["radii_before"]`` and ``meta["radii_after"]`` (finite,
    > 0), from which the fit takes the grain diameter. The delimiter is a comma, else a tab or semicolon if the
    header has one, else whitespace. Later lines starting with ``#`` are comments. Ids are read as exact integers
    (``9007199254740993`` stays itself); coordinates must be finite and at most
    :data:`~oddgrowth.analysis.data.displacement.MAX_COORDINATE` in magnitude.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "run.txt")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write("# x0 y0 x1 y1\\n0 1 2 3\\n")
    >>> read_wide_csv(path).positions_after.tolist()
    [[2.0, 3.0]]
    """
    source = _name(path)
    lines = _read_text(path) if _text is None else _text
    header = _csv_header(source, lines)
    sizes = {}  # meta key -> (column, factor): the first of WIDE_SIZE_COLUMNS present for each
    for name, key, factor in WIDE_SIZE_COLUMNS:
        if name in header.names and key not in sizes:
            sizes[key] = (name, factor)
    wanted = [*WIDE_COLUMNS, *(["id"] if "id" in header.names else []), *(name for name, _ in sizes.values())]
    table = _csv_columns(source, header, lines, wanted, need=WIDE_COLUMNS, integers=("id",),
                         coordinates=WIDE_COLUMNS)
    # x0, y0, x1, y1 are the first four columns of the parsed array: the positions are views of it, not copies
    before, after = table.array[:, 0:2], table.array[:, 2:4]
    if before.shape[0] > MAX_PARTICLES:
        _fail(source, f"{before.shape[0]} rows, beyond the limit of {MAX_PARTICLES} particles")
    ids = None
    if "id" in table:
        ids = _integer_ids(source, "column id", table["id"], before.shape[0])
    meta = {"format": "csv"}
    for key, (name, factor) in sizes.items():
        meta[key] = _check_radii(source, f"column {name}", table[name]) * factor
    return DisplacementData(source=source, positions_before=before, positions_after=after, ids=ids, meta=meta)
