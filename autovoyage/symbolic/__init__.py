"""Symbolic (CasADi) builders: each returns a named ``casadi.Function`` for code generation."""

from autovoyage.symbolic import allocation as allocation
from autovoyage.symbolic import csad as csad
from autovoyage.symbolic import pathgen as pathgen

__all__ = ["allocation", "csad", "pathgen"]
