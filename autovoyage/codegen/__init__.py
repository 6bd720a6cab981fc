"""Code generation: symbolic targets to C in ``generated/``, compiled and loaded on demand."""

from autovoyage.codegen.generate import check_generated as check_generated
from autovoyage.codegen.generate import write_generated as write_generated
from autovoyage.codegen.load import GeneratedFunction as GeneratedFunction
from autovoyage.codegen.load import load_generated as load_generated

__all__ = ["GeneratedFunction", "check_generated", "load_generated", "write_generated"]
