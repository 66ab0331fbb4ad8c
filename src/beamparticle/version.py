"""The package's version (one place: the package, the wheel and CITATION.cff read it)."""

__version__ = "0.1.0"
