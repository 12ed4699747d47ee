"""A matplotlib figure as an inline HTML image (the reports are one self-contained file)."""

from __future__ import annotations

import base64
import io


def png_img(fig) -> str:
    """``<img>`` of ``fig`` as an embedded PNG (90 dpi); the figure is closed."""
    import matplotlib.pyplot as plt
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    plt.close(fig)
    return ("<img src='data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()
            + "'/>")
