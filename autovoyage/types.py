"""Array aliases used in signatures.

Shapes are given in docstrings. Time series are component-major, as in
``scipy.integrate.solve_ivp``'s ``sol.y`` and CasADi's ``mapaccum``: a
trajectory of poses has shape ``(3, N)``, one sample has shape ``(3,)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["FloatArray"]

FloatArray = NDArray[np.float64]
