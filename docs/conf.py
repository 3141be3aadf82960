"""Sphinx configuration of the vibrobed documentation.

Build (offline: no intersphinx, MathJax served from the build itself)::

    pip install ".[docs]" && sphinx-build -W docs docs/_build/html

The gallery (``docs/examples/plot_*.py``) runs at build time; the reproduction report is
included from ``docs/paper/REPORT.md`` (written by ``vibrobed reproduce``, never by hand);
the help text of every command is generated from the argument parser into ``docs/_generated``.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS))  # docs/_ext: the GIF scraper of the gallery

import vibrobed  # noqa: E402

project = "vibrobed"
author = "the vibrobed developers"
copyright = "the vibrobed developers"
release = vibrobed.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx-mathjax-offline",
    "sphinx.ext.viewcode",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = [
    "_build", "_generated", "paper", "examples", "README.md", "check_site.py",
    "auto_examples/*.ipynb", "auto_examples/*.py", "auto_examples/*.zip", "auto_examples/*.json",
]
root_doc = "index"

# -- MyST ------------------------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# -- autodoc (NumPy-style docstrings through napoleon) ------------------------------------
autodoc_default_options = {"members": True, "undoc-members": True}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
napoleon_numpy_docstring = True
napoleon_google_docstring = False
napoleon_use_ivar = True  # "Attributes" as fields: no second description of dataclass fields

# -- HTML ------------------------------------------------------------------------------
html_theme = "furo"
html_title = f"vibrobed {release}"
html_static_path = ["_static"]
html_css_files = ["vibrobed.css"]
html_favicon = "_static/favicon.svg"
html_theme_options = {"navigation_with_keys": True}
html_last_updated_fmt = None
html_show_sourcelink = False

# -- the gallery -------------------------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": "examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "within_subsection_order": "FileNameSortKey",
    "image_scrapers": ("matplotlib", "_ext.gif_scraper.gif_scraper"),
    "capture_repr": ("_repr_html_",),  # Result and DataFrame tables; no reprs of Axes
    "write_computation_times": False,  # its page would load jQuery from a CDN
    "download_all_examples": False,
    "remove_config_comments": True,
    "show_memory": False,
    "show_signature": False,
    "reset_modules": ("matplotlib",),
    "abort_on_example_error": True,
}


# -- generated pieces: the help of every command, the verdicts table ---------------------------
def write_generated(app) -> None:
    """Write ``_generated/help-<command>.txt`` (the ``--help`` of each command) and ``verdicts.md``."""
    import argparse
    import json

    from vibrobed.cli.main import build_parser

    out = DOCS / "_generated"
    out.mkdir(exist_ok=True)
    os.environ["COLUMNS"] = "92"
    parser = build_parser()
    (out / "help-vibrobed.txt").write_text(parser.format_help())
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, p in sub.choices.items():
        p.prog = f"vibrobed {name}"
        (out / f"help-{name}.txt").write_text(p.format_help())
    verdicts = json.loads((DOCS / "paper" / "verdicts.json").read_text())
    rows = ["| claim | verdict | parts |", "|---|---|---|"]
    for n, v in verdicts.items():
        parts = "; ".join(f"{k}: {p}" for k, p in v["parts"].items()).replace("|", "\\|")
        rows.append(f"| {n}. {v['claim']} | **{v['verdict']}** | {parts} |")
    (out / "verdicts.md").write_text("\n".join(rows) + "\n")


def resolve_reexports(app, env, node, contnode):
    """Resolve ``vibrobed.Name`` (a name re-exported by the package) to where it is documented."""
    target = node.get("reftarget", "")
    if node.get("refdomain") != "py" or not target.startswith("vibrobed."):
        return None
    name, *rest = target.split(".")[1:]
    module = getattr(getattr(vibrobed, name, None), "__module__", None)
    if module in (None, "vibrobed") or not module.startswith("vibrobed."):
        return None
    return env.get_domain("py").resolve_xref(env, node["refdoc"], app.builder, node["reftype"],
                                             ".".join([module, name, *rest]), node, contnode)


def setup(app):
    app.connect("builder-inited", write_generated)
    app.connect("missing-reference", resolve_reexports)
