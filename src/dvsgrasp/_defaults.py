"""Defaults several modules share, written once."""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["default_real_dir", "name_in_real_dir"]


def default_real_dir() -> Path:
    """Where the real recordings are: ``$DVSGRASP_REAL_DATA``, else ``../shared/data/real`` from the working
    directory (the layout beside a checkout of this repository)."""
    env = os.environ.get("DVSGRASP_REAL_DATA")
    return Path(env) if env else Path.cwd() / ".." / "shared" / "data" / "real"


def name_in_real_dir(path: "str | os.PathLike[str]", data_dir: "str | os.PathLike[str] | None" = None) -> str:
    """``path`` relative to the real-data folder (``data_dir``, default :func:`default_real_dir`) when it lies there
    (two recordings may share a file name), else its file name."""
    root = Path(data_dir) if data_dir is not None else default_real_dir()
    try:
        return Path(path).resolve().relative_to(root.resolve()).as_posix()
    except (ValueError, OSError):
        return Path(path).name
