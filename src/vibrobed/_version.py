"""The version of vibrobed (one place: the package, its outputs and the docs read it here)."""

__version__ = "0.3.0"
