"""Shared by the chirality and handedness tests: the mirror image of a displacement dataset."""

from __future__ import annotations

from oddgrowth.analysis.data.displacement import DisplacementData


def mirror(data: DisplacementData) -> DisplacementData:
    """The mirror-image packing (:meth:`DisplacementData.mirrored`: reflected through the line y = c_y)."""
    return data.mirrored()
