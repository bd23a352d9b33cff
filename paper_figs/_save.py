"""Write a matplotlib figure to PNG atomically (temporary name in the same folder, then rename)."""

from __future__ import annotations

import os
import tempfile


def save_png_atomically(fig, path: str, dpi: int) -> str:
    """Save ``fig`` to ``path``; a failure leaves no partial or temporary file.  Closes the figure."""
    import matplotlib.pyplot as plt

    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=".oddgrowth-", suffix=".png")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=dpi, format="png")
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path
