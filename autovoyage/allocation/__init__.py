"""Thrust allocation: generalised force to six azimuths, a QP solved with OSQP by default."""

from autovoyage.allocation.azimuth_qp import Allocation as Allocation
from autovoyage.allocation.azimuth_qp import Capacity as Capacity
from autovoyage.allocation.azimuth_qp import ThrustAllocator as ThrustAllocator
from autovoyage.allocation.qp import AllocationWeights as AllocationWeights

__all__ = ["Allocation", "AllocationWeights", "Capacity", "ThrustAllocator"]
