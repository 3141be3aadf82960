"""Run keys: the hash that names a run by the settings that determine its result.

A run directory, a prepared bed and a sweep point are found by these keys, so they must
stay the same from one version to the next for the same run: settings added after
vibrobed 0.2 are left out while they hold their defaults (:data:`LATER_DEFAULTS`), and
settings that never change a result (:data:`OPERATIONAL`) are left out always.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any

from vibrobed.engines.registry import engine_kind

OPERATIONAL = ("checkpoint_every", "max_steps")  # settings that never change a run's result
# Settings added after vibrobed 0.2: left out of run and preparation keys while they
# hold their default, so every earlier run keeps its key (and its directory).
LATER_DEFAULTS = {
    "contact_law": "linear", "reference_velocity": 1.0, "friction_coefficient": None,
    "tangential_stiffness_ratio": 2.0 / 7.0, "rotation": False, "diameter_spread": 0.0,
    "engine": "soft", "event_samples_per_period": 2000, "event_cap_per_period": 10**8, "event_prepare_contact_time": 0.01,
    "event_preparation": "soft",
    "event_core_slack": 1e-4, "event_resting": True, "wall_tangential_factor": None,
    "event_tc_time": None, "flux_blocks": 9, "field_phases": 0, "wall_friction": None, "bottom_friction": None,
    "moreau_steps_per_period": 2000, "moreau_tolerance": 1e-4, "moreau_sweeps": 2000, "moreau_prepare_contact_time": 0.01,
}


def keyed(settings: dict[str, Any]) -> dict[str, Any]:
    """``settings`` without the later settings that hold their defaults (see LATER_DEFAULTS).

    An engine may keep some of its settings in its runs' keys even at their defaults (its kind's
    ``ALWAYS_KEYED``): the event engine keeps ``event_resting``, because event runs made before resting
    contacts existed ran the TC model alone and must not share a key with the runs made since."""
    always = engine_kind(settings.get("engine", "soft")).ALWAYS_KEYED
    return {k: v for k, v in settings.items()
            if not (k in LATER_DEFAULTS and v == LATER_DEFAULTS[k] and k not in always)}



def settings_hash(settings: dict[str, Any]) -> str:
    """A short, stable hash of a mapping of settings (keys sorted)."""
    return hashlib.sha256(json.dumps(settings, sort_keys=True).encode()).hexdigest()[:16]
