"""Defaults several modules share, written once."""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["default_real_dir"]


def default_real_dir() -> Path:
    """Where the real recordings are: ``$DVSGRASP_REAL_DATA``, else ``../shared/data/real`` from the working
    directory (the layout beside a checkout of this repository)."""
    env = os.environ.get("DVSGRASP_REAL_DATA")
    return Path(env) if env else Path.cwd() / ".." / "shared" / "data" / "real"
