"""Symbolic (CasADi) builders: each returns a named ``casadi.Function`` for code generation."""

from autovoyage.symbolic import allocation as allocation
from autovoyage.symbolic import backstepping as backstepping
from autovoyage.symbolic import csad as csad
from autovoyage.symbolic import observer as observer
from autovoyage.symbolic import pathgen as pathgen
from autovoyage.symbolic import pid as pid

__all__ = ["allocation", "backstepping", "csad", "observer", "pathgen", "pid"]
