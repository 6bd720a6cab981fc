"""COLREG rules 8 and 13-17: encounter assessment from CPA/TCPA, rule-keeping landscape zones."""

from __future__ import annotations

from typing import TYPE_CHECKING

from autovoyage._lazy import lazy_exports

# loaded on first use, so that the `encounters` subcommand's parser imports nothing heavy
_LAZY = {
    "ColregSettings": "autovoyage.colregs.situation",
    "EncounterMemory": "autovoyage.colregs.situation",
    "assess": "autovoyage.colregs.situation",
    "encounter_zones": "autovoyage.colregs.zones",
}
__getattr__, __dir__ = lazy_exports(__name__, _LAZY, globals())

if TYPE_CHECKING:
    from autovoyage.colregs.situation import ColregSettings as ColregSettings
    from autovoyage.colregs.situation import EncounterMemory as EncounterMemory
    from autovoyage.colregs.situation import assess as assess
    from autovoyage.colregs.zones import encounter_zones as encounter_zones

__all__ = ["ColregSettings", "EncounterMemory", "assess", "encounter_zones"]
