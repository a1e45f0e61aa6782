"""The registry of file formats: one entry per format, from which detection, reading, writing and the CLI's
choices are derived (once, when :mod:`dvsgrasp.io` is imported: an entry belongs in this file, not added later).
Adding a format is one private module (``read(path)`` or ``read_<name>(path)``, optionally ``iter_chunks`` and
``write``) plus one entry in the list below."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["FileFormat", "REGISTRY", "register_format"]


@dataclass(frozen=True)
class FileFormat:
    """One file format.

    Attributes
    ----------
    name : str
        The name :func:`dvsgrasp.read_events` takes as ``format=`` and :func:`detect_format` returns.
    module : str
        The private module of :mod:`dvsgrasp.io` that reads it (``read_<name>`` or ``read``, optionally
        ``iter_chunks[_<name>]`` and ``write``).
    description : str
        What the files are, for the docs.
    magic : tuple of bytes
        Prefixes of the file's first bytes that identify the format (checked before the extension).
    extensions : tuple of str
        File-name extensions that identify the format when no magic bytes do (lower case, with the dot).
    write_extensions : tuple of str
        Extensions :func:`dvsgrasp.write_events` maps to this format (none: not writable).
    """

    name: str
    module: str
    description: str
    magic: tuple[bytes, ...] = ()
    extensions: tuple[str, ...] = ()
    write_extensions: tuple[str, ...] = ()

    @property
    def writable(self) -> bool:
        return bool(self.write_extensions)


#: Every format, in the order the docs list them (magic bytes are tried in this order too).
REGISTRY: dict[str, FileFormat] = {}


def register_format(fmt: FileFormat) -> FileFormat:
    """Add a format to :data:`REGISTRY` (a name may be registered once)."""
    if fmt.name in REGISTRY:
        raise ValueError(f"format {fmt.name!r} is registered already")
    REGISTRY[fmt.name] = fmt
    return fmt


for _f in (
    # AEDAT 1.0 (6-byte records) is read by the same module as 2.0
    FileFormat("aedat2", "_aedat2", "jAER AEDAT 2.0: DVS128, DAVIS240/346", (b"#!AER-DAT2", b"#!AER-DAT1"),
               write_extensions=(".aedat",)),
    FileFormat("aedat3", "_aedat3", "AEDAT 3.1 polarity packets (DVS128 Gesture)", (b"#!AER-DAT3",)),
    FileFormat("aedat4", "_aedat4", "AEDAT 4.0 (DV software), read by the aedat package", (b"#!AER-DAT4",),
               (".aedat4",)),
    # Prophesee files start with '%' header lines that say which of the three they are (dvsgrasp.io._detect)
    FileFormat("evt2", "_prophesee", "Prophesee RAW EVT 2.0"),
    FileFormat("evt3", "_prophesee", "Prophesee RAW EVT 3.0"),
    FileFormat("dat", "_prophesee", "Prophesee DAT v2 (Event2D / EventCD, N-CARS)", extensions=(".dat",)),
    FileFormat("bin", "_bin", "N-MNIST / N-Caltech101 40-bit .bin", extensions=(".bin",)),
    FileFormat("es", "_es", "Event Stream .es (DVS / ATIS / generic), read by faery", (b"Event Stream",), (".es",)),
    FileFormat("csv", "_text", "text t x y p (.csv, .txt; .dvs: eDVS x y p t)", extensions=(".csv", ".txt", ".dvs"),
               write_extensions=(".csv", ".txt")),
    FileFormat("npz", "_npz", "numpy .npz with columns t, x, y, p", (b"PK\x03\x04", b"PK\x05\x06"), (".npz",),
               (".npz",)),
    FileFormat("npy", "_npy", "numpy .npy: structured, or bare (4, N) / (N, 4) with a layout", (b"\x93NUMPY",),
               (".npy",)),
    FileFormat("hdf5", "_hdf5", "HDF5 with datasets t, x, y, p, read by h5py", (b"\x89HDF\r\n\x1a\n",),
               (".h5", ".hdf5", ".hdf"), (".h5", ".hdf5")),
):
    register_format(_f)
