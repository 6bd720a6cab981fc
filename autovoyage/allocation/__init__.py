"""Thrust allocation: generalised force to azimuth thrusters, a QP.

Solved by default with the generated C of ``allocation_qp`` (solver ``"c"``) for CSAD's six
azimuths and the default weights, else with OSQP; see :class:`ThrustAllocator`.
"""

from autovoyage.allocation.azimuth_qp import Allocation as Allocation
from autovoyage.allocation.azimuth_qp import Capacity as Capacity
from autovoyage.allocation.azimuth_qp import ThrustAllocator as ThrustAllocator
from autovoyage.allocation.qp import AllocationWeights as AllocationWeights

__all__ = ["Allocation", "AllocationWeights", "Capacity", "ThrustAllocator"]
