"""Subcommands registered on the vibrobed command line (filled in by their issue)."""

from __future__ import annotations


def add_parsers(sub) -> None:
    """Add this module's subcommands to the ``vibrobed`` parser."""
