"""Sphinx helpers for AutoVoyage's documentation.

- ``.. stage-api:: autovoyage.sim`` documents one stage of the chain from its ``__all__``: the
  package's own exports, then every plain submodule that has an ``__all__``, less what the
  package re-exports (so each object is documented once, under its shortest public name).
  Subpackages are stages of their own and get their own page.
- ``reads`` is the notebook reader that ``nb_custom_formats`` names for the jupytext percent
  scripts in ``notebooks/``: it adds one hidden first cell that shows every matplotlib figure a
  cell leaves open as a PNG output below that cell. The notebooks select the Agg backend (they
  also run as plain scripts and under ``tests/test_notebooks.py``), which draws nothing into the
  notebook by itself.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re

import jupytext
import nbformat
from docutils import nodes
from docutils.parsers.rst import directives
from docutils.statemachine import StringList
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles

logger = logging.getLogger(__name__)

_SHOW_FIGURES = '''\
import io as _io

import matplotlib as _mpl
from IPython import get_ipython as _get_ipython
from IPython.display import Image as _Image
from IPython.display import display as _display


def _show_open_figures():
    """Show the figures a cell left open as PNG outputs (the inline backend does that itself)."""
    if "inline" in _mpl.get_backend():
        return
    import matplotlib.pyplot as plt

    for num in plt.get_fignums():
        buf = _io.BytesIO()
        plt.figure(num).savefig(buf, format="png", dpi=90, bbox_inches="tight")
        _display(_Image(data=buf.getvalue(), format="png"))
    plt.close("all")


_get_ipython().events.register("post_execute", _show_open_figures)
'''


def reads(text: str, **kwargs: object) -> nbformat.NotebookNode:
    """Read a jupytext percent script as a notebook with the figure-showing cell first.

    Parameters
    ----------
    text : str
        The script's text.
    **kwargs : object
        Passed to ``jupytext.reads`` (``fmt="py:percent"`` from ``nb_custom_formats``).

    Returns
    -------
    nbformat.NotebookNode
        The notebook, with one cell tagged ``remove-cell`` in front.
    """
    nb = jupytext.reads(text, **kwargs)
    nb.cells.insert(0, nbformat.v4.new_code_cell(_SHOW_FIGURES, metadata={"tags": ["remove-cell"]}))
    return nb


_LITERAL = re.compile(r"(``.*?``|`[^`]*`)")


def escape_bars(
    app: object, what: str, name: str, obj: object, options: object, lines: list[str]
) -> None:
    """Escape ``|`` in prose so that ``|f_i|^2`` is not read as an rST substitution.

    Docstrings write norms as ``|x|``; reStructuredText takes ``|...|`` for a substitution
    reference and warns. Literal blocks (after ``::``), doctests, line blocks and table rows,
    and inline literals and roles are left as they are. First, a formula displayed the
    plain-text way (a paragraph ending in one ``:``, a blank line, a block indented deeper that
    is no list or directive) becomes a literal block, which keeps its alignment.

    Parameters
    ----------
    app : sphinx.application.Sphinx
        The application.
    what : str
        The kind of object (``"module"``, ``"class"``, ...).
    name : str
        Its full name.
    obj : object
        The object.
    options : object
        The directive's options.
    lines : list of str
        The docstring's lines, changed in place.
    """
    _displays_as_literal(lines)
    literal_indent = None  # indent of the paragraph that opened a literal block
    prev = ""
    for i, line in enumerate(lines):
        stripped = line.strip()
        indent = len(line) - len(line.lstrip())
        if literal_indent is not None:
            if stripped and indent <= literal_indent:
                literal_indent = None
            else:
                continue
        if stripped.endswith("::"):
            literal_indent = indent
        if prev == "" and stripped.startswith(">>>"):
            prev = "doctest"
        if prev == "doctest" and stripped:
            continue
        prev = stripped
        if "|" not in line or stripped.startswith(("|", "+")):
            continue
        parts = _LITERAL.split(line)
        parts[::2] = [re.sub(r"(?<!\\)\|", r"\\|", part) for part in parts[::2]]
        lines[i] = "".join(parts)


def _displays_as_literal(lines: list[str]) -> None:
    """Turn ``text:`` + blank + deeper-indented non-list block into a literal block, in place."""
    for i in range(len(lines) - 2):
        head, blank, body = lines[i].rstrip(), lines[i + 1], lines[i + 2]
        if not head.endswith(":") or head.endswith("::") or blank.strip() or not body.strip():
            continue
        if len(body) - len(body.lstrip()) <= len(head) - len(head.lstrip()):
            continue
        if re.match(r"\s*([-*+]\s|\.\.\s|\d+[.)]\s|>>>|:\w)", body):
            continue
        lines[i] = head + ":"


def _exported(module: object) -> set[int]:
    """Ids of the classes and functions a module lists in ``__all__``."""
    objs = (getattr(module, name, None) for name in getattr(module, "__all__", ()))
    return {id(obj) for obj in objs if inspect.isclass(obj) or inspect.isroutine(obj)}


class StageAPI(SphinxDirective):
    """``.. stage-api:: package``: the public API of one stage, from the ``__all__`` lists."""

    required_arguments = 1
    has_content = False
    option_spec = {"show-inheritance": directives.flag}

    def _automodule(self, name: str, exclude: list[str]) -> list[str]:
        lines = [f".. automodule:: {name}", "   :members:"]
        if "show-inheritance" in self.options:
            lines.append("   :show-inheritance:")
        if exclude:
            lines.append(f"   :exclude-members: {', '.join(exclude)}")
        return [*lines, ""]

    def _import(self, name: str) -> object | None:
        try:
            return importlib.import_module(name)
        except Exception as exc:  # noqa: BLE001 - reported as a warning, an error under -W
            logger.warning(
                "stage-api: cannot import %s: %s: %s",
                name,
                type(exc).__name__,
                exc,
                location=self.get_location(),
            )
            return None

    def run(self) -> list[nodes.Node]:
        """Expand into ``automodule`` directives and parse them in place.

        Returns
        -------
        list of docutils.nodes.Node
            The parsed content.
        """
        name = self.arguments[0]
        package = self._import(name)
        if package is None:
            return []
        lines = self._automodule(name, [])
        if hasattr(package, "__path__"):
            done = _exported(package)
            for info in pkgutil.iter_modules(package.__path__):
                if info.ispkg or info.name.startswith("_"):
                    continue
                sub = self._import(f"{name}.{info.name}")
                if sub is None:
                    continue
                public = list(getattr(sub, "__all__", ()))
                exclude = [n for n in public if id(getattr(sub, n, None)) in done]
                if len(exclude) == len(public):
                    continue
                title = f"``{sub.__name__}``"
                lines += [title, "-" * len(title), "", *self._automodule(sub.__name__, exclude)]
        node = nodes.container()
        nested_parse_with_titles(
            self.state, StringList(lines, source=self.get_source_info()[0]), node
        )
        return node.children


def setup(app: object) -> dict[str, object]:
    """Register the ``stage-api`` directive.

    Parameters
    ----------
    app : sphinx.application.Sphinx
        The application.

    Returns
    -------
    dict
        Extension metadata.
    """
    app.add_directive("stage-api", StageAPI)
    app.connect("autodoc-process-docstring", escape_bars, priority=400)  # before numpydoc
    return {"parallel_read_safe": True, "parallel_write_safe": True}
