"""Shared by the chirality and handedness tests: the mirror image of a displacement dataset."""

from __future__ import annotations

import numpy as np

from oddgrowth.analysis.data.displacement import DisplacementData


def mirror(data: DisplacementData) -> DisplacementData:
    """Flip y in both position arrays (and the centre): the mirror-image packing."""
    flip = np.array([1.0, -1.0])
    return DisplacementData(f"{data.source} (mirror)", data.positions_before * flip, data.positions_after * flip,
                            center=None if data.center is None else data.center * flip, r_out=data.r_out, R=data.R,
                            meta=dict(data.meta), growth=data.growth)
