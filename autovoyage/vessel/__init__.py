"""The vessel: CSAD's published parameters."""

from autovoyage.vessel.csad import AddedMass as AddedMass
from autovoyage.vessel.csad import Azimuths as Azimuths
from autovoyage.vessel.csad import CSADParameters as CSADParameters
from autovoyage.vessel.csad import Damping as Damping
from autovoyage.vessel.csad import Hull as Hull

__all__ = ["AddedMass", "Azimuths", "CSADParameters", "Damping", "Hull"]
