"""Symbolic (CasADi) builders: each returns a named ``casadi.Function`` for code generation."""

from autovoyage.symbolic import allocation as allocation
from autovoyage.symbolic import csad as csad

__all__ = ["allocation", "csad"]
