"""Symbolic (CasADi) builders: each returns a named ``casadi.Function`` for code generation."""

from autovoyage.symbolic import allocation as allocation
from autovoyage.symbolic import backstepping as backstepping
from autovoyage.symbolic import closed_loop as closed_loop
from autovoyage.symbolic import csad as csad
from autovoyage.symbolic import layout as layout
from autovoyage.symbolic import observer as observer
from autovoyage.symbolic import pathgen as pathgen
from autovoyage.symbolic import pid as pid
from autovoyage.symbolic import rk4 as rk4
from autovoyage.symbolic import tuning as tuning

__all__ = ["allocation", "backstepping", "closed_loop", "csad", "layout", "observer", "pathgen",
           "pid", "rk4", "tuning"]
