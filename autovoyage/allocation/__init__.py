"""Thrust allocation: generalised force to azimuth thrusters, a QP exact at any demand.

Solved by default with the generated C of ``allocation_step`` (solver ``"c"``: the closed form
where it is optimal, else DAQP on windows of facets; exact, and the fastest in
``benchmarks/bench_allocation.py``) for CSAD's six azimuths and the default weights, else
with OSQP (slow and often falling back on saturated demands: measured, see the README); see
:class:`ThrustAllocator`.
"""

from autovoyage.allocation.azimuth_qp import Allocation as Allocation
from autovoyage.allocation.azimuth_qp import Capacity as Capacity
from autovoyage.allocation.azimuth_qp import ThrustAllocator as ThrustAllocator
from autovoyage.allocation.qp import AllocationWeights as AllocationWeights

__all__ = ["Allocation", "AllocationWeights", "Capacity", "ThrustAllocator"]
