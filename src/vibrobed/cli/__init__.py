"""The ``vibrobed`` command: one module per subcommand, each a thin layer over the Python API."""

from vibrobed.cli.main import main

__all__ = ["main"]
