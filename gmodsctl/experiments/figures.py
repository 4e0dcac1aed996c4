"""Figures written byte for byte the same on every run: no date in an SVG's metadata, a
fixed salt for its element ids, and the write atomic (a reader never sees half a file)."""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Any


def figure_bytes(fig: Any, fmt: str, description: str | None = None) -> bytes:
    """``fig`` (a matplotlib Figure) as PNG or SVG bytes without a timestamp."""
    import matplotlib

    meta: dict[str, str | None] = {"Date": None} if fmt == "svg" else {}
    if description:
        meta["Description"] = description
    buf = io.BytesIO()
    with matplotlib.rc_context({"svg.hashsalt": "gmodsctl"}):
        fig.savefig(buf, format=fmt, metadata=meta, bbox_inches="tight")
    return buf.getvalue()


def save_figure(fig: Any, path: Path, description: str | None = None) -> Path:
    """Write ``fig`` to ``path`` (format from the suffix), atomically."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(figure_bytes(fig, path.suffix.lstrip("."), description))
    os.replace(tmp, path)
    return path
