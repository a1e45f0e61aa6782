"""Which format a file is in: magic bytes first, then the file name's extension."""

from __future__ import annotations

import os

from ..errors import FormatError
from ._common import read_prefix
from ._formats import REGISTRY

__all__ = ["FORMATS", "EXTENSIONS", "detect_format", "sniff"]

#: Every format name :func:`dvsgrasp.read_events` understands (the registry's, in its order).
FORMATS = tuple(REGISTRY)

#: Extension -> format, for files whose first bytes announce none (``.raw``: EVT 2 or EVT 3, the header says which).
EXTENSIONS: dict[str, str | None] = {ext: f.name for f in REGISTRY.values() for ext in f.extensions}
EXTENSIONS[".raw"] = None


def _prophesee_header(head: bytes) -> str | None:
    """``evt2``/``evt3``/``dat`` from the ``%`` header lines of a Prophesee file, or ``None``."""
    text = head.decode("latin-1").lower()
    lines = []
    for line in text.split("\n"):
        if not line.startswith("%"):
            break
        lines.append(line[1:].strip())
    for line in lines:
        compact = line.replace(" ", "").replace("=", "")
        if compact.startswith("evt3") or "formatevt3" in compact or "evt3.0" in compact:
            return "evt3"
        if compact.startswith("evt2") or "formatevt2" in compact or "evt2.0" in compact:
            return "evt2"
    for line in lines:
        if "data file containing" in line or "event2d" in line or "eventcd" in line:
            return "dat"
    return None


def sniff(head: bytes, path: str = "") -> str | None:
    """The format the first bytes of a file announce, or ``None`` when they announce none."""
    for f in REGISTRY.values():
        if any(head.startswith(m) for m in f.magic):
            return f.name
    if head.startswith(b"%"):
        found = _prophesee_header(head)
        if found:
            return found
        ext = os.path.splitext(path)[1].lower()
        if ext == ".dat":
            return "dat"
        if ext == ".raw":
            return "evt3"  # Prophesee's default RAW encoding since Gen4; EVT 2 files say so in the header
    return None


def detect_format(path: "str | os.PathLike[str]") -> str:
    """The format name of ``path``: its magic bytes first, then its extension.

    Returns one of :data:`FORMATS`.

    Raises
    ------
    FormatError
        Neither the first bytes nor the extension identify a supported format.
    FileNotFoundError
        ``path`` does not exist.
    """
    path = os.fspath(path)
    head = read_prefix(path, 8192)
    found = sniff(head, path)
    if found:
        return found
    ext = os.path.splitext(path)[1].lower()
    if ext == ".aedat":
        if head.startswith(b"#"):
            first_line = head.split(b"\n", 1)[0][:40]
            raise FormatError(
                f"{path}: an .aedat file whose first line is {first_line!r}; "
                "expected '#!AER-DAT2.0', '#!AER-DAT3.1' or '#!AER-DAT4.0'"
            )
        raise FormatError(f"{path}: an .aedat file without an AEDAT header at byte 0 (AEDAT 1.0 is not supported)")
    fmt = EXTENSIONS.get(ext)
    if fmt is None and ext == ".raw":
        raise FormatError(f"{path}: a .raw file without a Prophesee '%' header at byte 0; expected EVT 2.0 or EVT 3.0")
    if fmt is None:
        raise FormatError(
            f"{path}: unknown event format (first bytes {head[:12]!r}, extension {ext or 'none'!r}); "
            f"supported: {', '.join(FORMATS)}"
        )
    return fmt
