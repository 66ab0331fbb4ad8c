"""Versions of the package and its dependencies, recorded in every run."""

from __future__ import annotations

import functools
import hashlib
import platform
import sys
from importlib import metadata
from pathlib import Path

__all__ = ["versions", "version_line", "source_digest", "DEPENDENCIES"]

#: the files of the package whose contents make its results: its code and its data
SOURCE_SUFFIXES = (".py", ".csv", ".json", ".toml")

#: distributions whose versions are reported (import name is irrelevant here)
DEPENDENCIES = (
    "numpy",
    "scipy",
    "scikit-fem",
    "shapely",
    "scikit-image",
    "matplotlib",
    "meshio",
    "pydantic",
    "typer",
    "rich",
    "scikit-sparse",
    "dask",
    "distributed",
)


def _version(distribution: str) -> str | None:
    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return None


@functools.cache
def source_digest() -> str:
    """A hash (16 hex digits) of the package's code and data files as installed.

    Two installs with the same digest compute the same results from the same inputs
    and dependencies; a development change that keeps the version number changes it.
    """
    root = Path(__file__).resolve().parent
    digest = hashlib.blake2b(digest_size=8)
    for path in sorted(root.rglob("*")):
        if path.suffix in SOURCE_SUFFIXES and "__pycache__" not in path.parts:
            digest.update(path.relative_to(root).as_posix().encode())
            digest.update(b"\0")
            digest.update(path.read_bytes())
            digest.update(b"\0")
    return digest.hexdigest()


def versions() -> dict[str, str | None]:
    """Return the versions of beamparticle (and the digest of its source), Python and each
    dependency (None if absent)."""
    from beamparticle.version import __version__

    found = {
        "beamparticle": __version__,
        "beamparticle_source": source_digest(),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
    }
    found.update({name: _version(name) for name in DEPENDENCIES})
    return found


def version_line() -> str:
    """Return the line ``beamparticle --version`` prints: the package and its version."""
    from beamparticle.version import __version__

    return f"beamparticle {__version__}"
