"""Headless matplotlib for the figure writers of the stages."""

from __future__ import annotations

import os
import uuid
from pathlib import Path


def pyplot_into(out_dir):
    """(pyplot with the non-interactive Agg backend, ``out_dir`` as a created Path)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return plt, out


def save_atomic(fig, path: Path, dpi: int) -> Path:
    """``fig`` to ``path`` (format from its suffix) through a temporary beside it, renamed."""
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.{uuid.uuid4().hex}.tmp{path.suffix}")
    try:
        fig.savefig(tmp, dpi=dpi, format=path.suffix.lstrip("."))
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def save_png_pdf(fig, out_dir: Path, stem: str, dpi: int) -> list[Path]:
    """``stem``.png and ``stem``.pdf, atomically; the layout is computed once (a first draw),
    then frozen for both formats."""
    fig.canvas.draw()
    fig.set_layout_engine("none")
    return [save_atomic(fig, Path(out_dir) / f"{stem}.{ext}", dpi) for ext in ("png", "pdf")]

