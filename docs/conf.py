"""Sphinx configuration of the hookload user guide: ``sphinx-build -W docs docs/_build/html``.

The pages are Markdown (MyST); the reports that the commands write into ``docs/`` (validation,
field, linear analysis) are pages of the guide as they are written, never edited here; the API
reference is made from the docstrings (numpydoc style, read by napoleon).
"""
from importlib.metadata import version as _version

project = "hookload"
release = _version("hookload")
extensions = ["myst_parser", "sphinx.ext.autodoc", "sphinx.ext.napoleon"]
source_suffix = {".md": "markdown"}
exclude_patterns = ["_build"]
myst_heading_anchors = 3
napoleon_google_docstring = False
napoleon_numpy_docstring = True
autodoc_member_order = "bysource"
autodoc_typehints = "description"
html_theme = "furo"   # a theme made for reading documentation: a wide text column, code and tables that scroll
html_title = "hookload user guide"
