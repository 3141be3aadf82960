"""A sphinx-gallery image scraper for animations: every ``*.gif`` an example writes into its
working directory is moved into the gallery's image folder and embedded below the code block
(sphinx-gallery's own scraper only sees matplotlib figures)."""

from __future__ import annotations

import shutil
from pathlib import Path


def gif_scraper(block, block_vars, gallery_conf, **kwargs) -> str:
    from sphinx_gallery.scrapers import figure_rst

    gifs = sorted(Path.cwd().glob("*.gif"))
    names = []
    for gif in gifs:
        target = Path(next(block_vars["image_path_iterator"])).with_suffix(".gif")
        shutil.move(gif, target)
        names.append(str(target))
    return figure_rst(names, gallery_conf["src_dir"]) if names else ""

