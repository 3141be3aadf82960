"""What a contact law declares. Every module of :mod:`vibrobed.contact.laws` is one law.

A law is one file, ``src/vibrobed/contact/laws/<name>.py``; its file name is the law's name
(``--law <name>``, ``contact_law = "<name>"``) and :mod:`vibrobed.contact.registry` finds it there. The
module holds, each with its formula and units in the docstring:

``DESCRIPTION``
    One line naming the law.
``PARAMETERS``
    The settings it reads besides (ε, t_c), each a :class:`Parameter`: a field of the run
    configuration and of :class:`~vibrobed.contact.model.ContactModel` of the same name, its
    command-line flag and its meaning. ``()`` when it reads none.
``HISTORY``
    The names of its per-contact history slots, ``()`` when it has none. The kernels keep
    one float per contact for the law (beside the Coulomb spring ξ), carried over list
    rebuilds by grain pair and saved in checkpoints, so at most one slot.
``constants(restitution, contact_time, *, tangential_ratio, wall_factor, **parameters)``
    The inversion of (ε, t_c) of a head-on pair of d0 grains into the kernel constants, per
    unit grain mass m0, named as the law fields of the kernels' ``Params`` record:
    ``kn`` and ``kn_wall`` (pair and wall stiffness), ``k2_ratio``, ``cn`` and ``cn_wall``
    (normal dashpot constants), ``ct`` and ``ct_wall`` (tangential). ``parameters`` are the
    values of ``PARAMETERS``, by field name. A field the law leaves out is 0 in the kernels.
``derived(constants, side_factor, side_t_factor)``
    The constants a user reads (``vibrobed params``, results), with their usual names.
``contacts(constants, side_factor, speed)``
    Head-on (t_c [cs], ε) of a pair, of a grain on the bottom and on a side wall, at normal
    impact speed ``speed`` [mm/cs]: ``{"pair": …, "bottom": …, "side_wall": …}``.
``pair_coefficients(p, m_eff, r_ratio)``, ``wall_coefficients(p, m, r_ratio)``
    Compiled (numba, ``inline="always"``): (stiffness, normal dashpot, tangential dashpot) of
    a contact of reduced mass ``m_eff`` (pair) or grain mass ``m`` (wall) [m0], from the
    kernel parameters ``p``; ``r_ratio`` is R_eff/(d0/4) (pair) or R/(d0/2) (wall).
``normal(p, delta, vn, k, cn, ct, hist)``
    Compiled: the normal force F_n (per m0) at overlap ``delta`` [mm] and approach rate
    ``vn`` [mm/cs] (> 0 approaching) for the contact's coefficients, and its history slot
    ``hist`` (0 without history); returns (F_n, tangential dashpot at this overlap,
    tangential spring base (the Coulomb spring is ``kt_ratio`` times it), new ``hist``).

and, where the law needs them:

``extra_summary(constants, side_factor, parameters)``
    Figures for :meth:`~vibrobed.contact.model.ContactModel.summary` beyond ``derived``
    (e.g. Hertz: (t_c, ε) at other impact speeds). Default: none.
``plastic_overlap(restitution)``
    Where the force of a head-on contact of this restitution ends, as a fraction of its
    largest overlap (``vibrobed collide`` measures the contact time to there). Default 0.
``oscillators(constants, side_factor, side_t_factor, speed)``
    Each partner's contact (``"pair"``, ``"bottom"``, ``"side_wall"``) linearised at its
    stiffest point in a head-on impact at ``speed`` [mm/cs], as an :class:`Oscillator`:
    what the soft engine's stability check reads (:mod:`vibrobed.engines.soft.stability`).
    Default: the damped linear oscillator with the law's head-on (t_c, ε) of ``contacts``
    (exact for a linear law; a partner that never rebounds is left out) and no tangential
    dashpot.
``ABRUPT_END``
    True when the normal force jumps to zero as the contact ends (a dashpot still pulling
    at the separation speed): ``vibrobed collide`` then takes a finer step. Default False.

The soft engine specialises its kernels on the law's module (:func:`~vibrobed.engines.soft.
kernels.integrators.make_kernels`), so the compiled functions are found there by these names.
See docs/contact-laws.md.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from types import ModuleType
from typing import Any

REQUIRED = ("DESCRIPTION", "PARAMETERS", "HISTORY", "constants", "derived", "contacts", "pair_coefficients",
            "wall_coefficients", "normal")
COMPILED = ("pair_coefficients", "wall_coefficients", "normal")
MAX_HISTORY = 1  # law slots per contact in the kernels' history arrays


@dataclass(frozen=True)
class Parameter:
    """A setting a law reads besides (ε, t_c).

    field : its name in the run configuration and in :class:`~vibrobed.contact.model.ContactModel`.
    flag : its command-line flag (``vibrobed run``, ``params``, ``collide``).
    meaning : one line with its unit, the flag's help text.
    """

    field: str
    flag: str
    meaning: str


@dataclass(frozen=True)
class Oscillator:
    """A contact linearised: ẍ + c ẋ + k x = 0 for the overlap, per unit of the contact's normal
    reduced mass (m0/2 for a d0 pair, m0 on a wall).

    k [cs⁻²], c [cs⁻¹] : the normal stiffness and dashpot;
    c_t [cs⁻¹] : the tangential dashpot on the same mass (the slip of grains that do not rotate);
    k_t [cs⁻²] : the tangential spring's base (Coulomb friction's spring is ``tangential_stiffness_ratio`` × it);
    overlap [mm] : the largest overlap of the impact, undamped (an upper bound).
    """

    k: float
    c: float
    c_t: float
    k_t: float
    overlap: float


def _oscillators_from_contacts(module):
    def oscillators(constants: dict, side_factor: float, side_t_factor: float, speed: float) -> dict:
        out = {}
        for where, (t, eps) in module.contacts(constants, side_factor, speed).items():
            if math.isfinite(t) and eps > 0.0:
                mu = -math.log(eps) / t
                k = (math.pi / t) ** 2 + mu * mu
                out[where] = Oscillator(k, 2.0 * mu, 0.0, k, speed / math.sqrt(k))
        return out

    return oscillators


def _no_extra_summary(constants: dict, side_factor: float, parameters: dict) -> dict:
    return {}


def _no_plastic_overlap(restitution: float) -> float:
    return 0.0


@dataclass(frozen=True)
class Law:
    """One contact law: its module's declarations, checked (see the module docstring)."""

    name: str
    module: ModuleType
    description: str
    parameters: tuple[Parameter, ...]
    history: tuple[str, ...]
    constants: Callable[..., dict[str, float]]
    derived: Callable[[dict, float, float], dict]
    contacts: Callable[[dict, float, float], dict]
    extra_summary: Callable[[dict, float, dict], dict]
    plastic_overlap: Callable[[float], float]
    oscillators: Callable[[dict, float, float, float], dict]
    abrupt_end: bool

    @classmethod
    def of(cls, name: str, module: ModuleType) -> Law:
        """The law declared by ``module``; TypeError naming what is missing or malformed."""
        where = f"contact law {name!r} ({getattr(module, '__file__', module.__name__)})"
        missing = [a for a in REQUIRED if not hasattr(module, a)]
        if missing:
            raise TypeError(f"{where} does not declare {', '.join(missing)}")
        uncompiled = [a for a in COMPILED if not hasattr(getattr(module, a), "py_func")]
        if uncompiled:
            raise TypeError(f"{where}: {', '.join(uncompiled)} must be compiled (vibrobed._jit.njit)")
        params = tuple(module.PARAMETERS)
        if not all(isinstance(p, Parameter) for p in params):
            raise TypeError(f"{where}: PARAMETERS must be vibrobed.contact.law.Parameter records")
        history = tuple(module.HISTORY)
        if len(history) > MAX_HISTORY or not all(isinstance(h, str) for h in history):
            raise TypeError(f"{where}: HISTORY names at most {MAX_HISTORY} slot(s) per contact, got {history!r}")
        return cls(
            name=name, module=module, description=str(module.DESCRIPTION), parameters=params, history=history,
            constants=module.constants, derived=module.derived, contacts=module.contacts,
            extra_summary=getattr(module, "extra_summary", _no_extra_summary),
            plastic_overlap=getattr(module, "plastic_overlap", _no_plastic_overlap),
            oscillators=getattr(module, "oscillators", None) or _oscillators_from_contacts(module),
            abrupt_end=bool(getattr(module, "ABRUPT_END", False)),
        )

    def values(self, source: Any) -> dict[str, Any]:
        """The law's parameters read from ``source`` (a ContactModel or a run configuration), by field name."""
        return {p.field: getattr(source, p.field) for p in self.parameters}
