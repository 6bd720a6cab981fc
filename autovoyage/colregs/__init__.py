"""COLREG rules 8 and 13-17: encounter assessment from CPA/TCPA, rule-keeping landscape zones."""

from autovoyage.colregs.situation import ColregSettings as ColregSettings
from autovoyage.colregs.situation import EncounterMemory as EncounterMemory
from autovoyage.colregs.situation import assess as assess
from autovoyage.colregs.zones import encounter_zones as encounter_zones

__all__ = ["ColregSettings", "EncounterMemory", "assess", "encounter_zones"]
