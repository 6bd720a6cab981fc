"""Sphinx configuration: API reference (autodoc + numpydoc) and the executed notebooks (myst-nb).

Built by ``make docs`` (``sphinx-build -W --keep-going -E -b html docs docs/_build/html``),
offline; ``tests/test_docs.py`` builds it too, without executing the notebooks.
Environment variables:

- ``AUTOVOYAGE_DOCS_EXECUTE``: ``1`` (default) executes every notebook at build time, ``0``
  renders them without outputs (``tests/test_docs.py``), ``cache`` reuses jupyter-cache's
  outputs of unchanged notebooks.
- ``AUTOVOYAGE_DOCS_CHECKS``: comma-separated numpydoc validation checks, replacing
  ``NUMPYDOC_CHECKS`` below (e.g. ``PR01,PR02,RT01`` or ``all``); failures are warnings, so
  errors under ``-W``.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
# Document, and run the notebooks on, the autovoyage of this tree (the kernels inherit the
# environment), whatever else is installed.
sys.path[:0] = [str(DOCS / "_ext"), str(ROOT)]
os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))

# As tests/test_notebooks.py: shorter horizons, every check still run. The notebook kernels
# inherit this process' environment.
os.environ.setdefault("AUTOVOYAGE_FAST", "1")
os.environ.setdefault("MPLBACKEND", "Agg")

import autovoyage  # noqa: E402

project = "AutoVoyage"
author = "AutoVoyage contributors"
copyright = "AutoVoyage contributors"  # noqa: A001 - Sphinx's name
version = release = autovoyage.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_nb",
    "autovoyage_docs",
]

exclude_patterns = ["_build", "_ext", "conf.py", "**/.ipynb_checkpoints", "**/__pycache__"]
# Notebooks are the jupytext percent scripts of notebooks/ (docs/notebooks links there).
nb_custom_formats = {".py": ["autovoyage_docs.reads", {"fmt": "py:percent"}]}

# -- API (autodoc + numpydoc) ---------------------------------------------------------------
autodoc_member_order = "bysource"  # with __all__: in its order
autodoc_default_options = {"members": True}
autodoc_typehints = "signature"
autodoc_type_aliases = {"FloatArray": "FloatArray"}  # not numpy's expansion of the alias
autodoc_preserve_defaults = True
numpydoc_show_class_members = False  # autodoc documents the members; no second listing
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# Every public function and class documents each parameter (PR01), documents no parameter
# it lacks (PR02) and says what it returns (RT01); a failure is a warning, so -W fails.
NUMPYDOC_CHECKS = ["PR01", "PR02", "RT01"]
_checks = os.environ.get("AUTOVOYAGE_DOCS_CHECKS")
numpydoc_validation_checks = set(
    NUMPYDOC_CHECKS if _checks is None else filter(None, _checks.split(","))
)

# -- notebooks (myst-nb) --------------------------------------------------------------------
_execute = os.environ.get("AUTOVOYAGE_DOCS_EXECUTE", "1").strip().lower()
nb_execution_mode = {"0": "off", "off": "off", "cache": "cache"}.get(_execute, "force")
nb_execution_timeout = 600
nb_execution_raise_on_error = False  # a failing claim is a warning: an error under -W
nb_execution_in_temp = True  # the notebooks write their PNGs to the working directory
nb_execution_show_tb = True
nb_merge_streams = True

# -- HTML -----------------------------------------------------------------------------------
html_theme = "alabaster"
html_title = f"AutoVoyage {release}"
html_static_path: list[str] = []
html_theme_options = {
    "description": "Ship transit for CSAD through CasADi-generated C",
    "page_width": "1320px",
    "sidebar_width": "300px",
}
