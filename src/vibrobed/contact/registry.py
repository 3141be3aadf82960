"""The contact laws vibrobed knows: the modules of :mod:`vibrobed.contact.laws`, by file name.

Adding a law is adding its file there (what it declares: :mod:`.law`); everything else,
the config's ``contact_law`` choices, the command-line help and flags, the tests, reads
this module. :data:`LAW_NAMES` is read from the folder without importing any law, so the
config can take its choices from it; :func:`law` imports a law's module and checks it.
See docs/contact-laws.md.
"""

from __future__ import annotations

import importlib
import pkgutil
from functools import cache
from pathlib import Path

from vibrobed.contact.law import Law, Parameter

DEFAULT = "linear"  # the paper's law (Eqs. 1–2), first in every list
_FOLDER = Path(__file__).parent / "laws"
_PACKAGE = "vibrobed.contact.laws"


def discover(folder: Path = _FOLDER, default: str = DEFAULT) -> tuple[str, ...]:
    """The law names in ``folder``: its modules (not ``_private`` ones), ``default`` first, then by name."""
    names = sorted(m.name for m in pkgutil.iter_modules([str(folder)]) if not m.ispkg and not m.name.startswith("_"))
    return tuple(n for n in names if n == default) + tuple(n for n in names if n != default)


LAW_NAMES = discover()
LAWS = {name: i for i, name in enumerate(LAW_NAMES)}  # name → its index (ContactModel.law_id)


def law_id(name: str) -> int:
    """The index of law ``name`` in :data:`LAW_NAMES`; ValueError for an unknown name."""
    try:
        return LAWS[name]
    except KeyError:
        raise ValueError(f"unknown contact law {name!r} (known: {', '.join(LAW_NAMES)})") from None


@cache
def law(name: str) -> Law:
    """The law ``name``: its module's declarations, checked (ValueError for an unknown name)."""
    law_id(name)
    return Law.of(name, importlib.import_module(f"{_PACKAGE}.{name}"))


def parameters() -> tuple[Parameter, ...]:
    """Every law's parameters, each field once (laws that share a field declare it alike)."""
    seen: dict[str, Parameter] = {}
    for name in LAW_NAMES:
        for p in law(name).parameters:
            if seen.setdefault(p.field, p) != p:
                raise TypeError(f"contact law {name!r} declares {p.field!r} unlike another law: {p} vs {seen[p.field]}")
    return tuple(seen.values())


def parameter_flags() -> dict[str, tuple[str, str]]:
    """{config field: (command-line flag, help)} of every law's parameters."""
    return {p.field: (p.flag, p.meaning) for p in parameters()}


def law_help() -> str:
    """The ``--law`` help line: the known laws, the default (the paper's) marked."""
    return "contact law: " + ", ".join(f"{n} (the paper)" if n == DEFAULT else n for n in LAW_NAMES)
