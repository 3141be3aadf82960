"""Open every page of the built documentation in headless Chromium and fail on what a reader would see broken.

    python docs/check_site.py [docs/_build/html] [--screenshots DIR] [--chromium /usr/bin/chromium]

The site is served on 127.0.0.1 (a free port) for the time of the check. Every HTML page is
loaded in Chromium (Debian's ``chromium``, driven by Playwright with ``executable_path``; no
browser is downloaded). A page fails on

* a console error or an uncaught JavaScript exception;
* a request that fails or answers ≥ 400 (a missing stylesheet, script, font or image), or any
  request that leaves 127.0.0.1 (the site must work offline);
* an image that does not load (``naturalWidth == 0`` once loading has finished);
* an internal link to a file that does not exist, or to an anchor the target page lacks;
* no main text (fewer than 80 characters in the page's main element; the search page is
  loaded with a query and must find something);
* math that MathJax did not render, or rendered as an error.

Prints one line per problem, a summary, and ``pages: N passed, M failed``; exits 1 if a page failed.
"""

from __future__ import annotations

import argparse
import functools
import http.server
import sys
import threading
import time
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urldefrag, urlparse

SKIP_DIRS = ("_static", "_sources", "_images", "_downloads/", "_generated")
MIN_TEXT = 80
SEARCH = "convection"
SCREENSHOT_PAGES = {"index.html": "index", "model.html": "model", "auto_examples/index.html": "gallery",
                    "report.html": "report", "auto_examples/plot_5_animation.html": "animation"}

IMAGES_LOADED = """async () => {
  for (const img of document.images) img.loading = "eager";
  await Promise.all(Array.from(document.images).map(img => img.complete ? null :
      new Promise(done => { img.addEventListener("load", done); img.addEventListener("error", done); })));
  return Array.from(document.images).map(img => [img.currentSrc || img.src, img.naturalWidth]);
}"""
MAIN_TEXT = """() => {
  const main = document.querySelector("article[role=main]") || document.querySelector("main") || document.body;
  return main ? main.innerText.trim() : "";
}"""
MATH = """async () => {
  const math = document.querySelectorAll(".math").length;
  if (!math) return [0, 0, 0];
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) await MathJax.startup.promise;
  return [math, document.querySelectorAll("mjx-container").length, document.querySelectorAll("mjx-merror").length];
}"""


class _Ids(HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs):
        for k, v in attrs:
            if k in ("id", "name") and v:
                self.ids.add(v)


@functools.cache
def anchors(path: Path) -> frozenset[str]:
    p = _Ids()
    p.feed(path.read_text(encoding="utf-8", errors="replace"))
    return frozenset(p.ids)


def pages_of(root: Path) -> list[str]:
    out = []
    for p in sorted(root.rglob("*.html")):
        rel = p.relative_to(root).as_posix()
        if not any(rel.startswith(d) for d in SKIP_DIRS):
            out.append(rel)
    return out


def serve(root: Path) -> tuple[http.server.ThreadingHTTPServer, str]:
    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(Quiet, directory=str(root)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server, f"http://127.0.0.1:{server.server_address[1]}/"


def link_target(root: Path, base: str, href: str) -> tuple[Path | None, str]:
    """The file an internal link points to (None if it leaves the site) and its fragment."""
    url, frag = urldefrag(href)
    if not url.startswith(base):
        return None, ""
    url = url.split("?", 1)[0]
    rel = unquote(url[len(base):])
    path = root / rel
    if rel == "" or rel.endswith("/"):
        path = path / "index.html"
    return path, frag


def check_page(page, root: Path, base: str, rel: str, shots: Path | None) -> tuple[list[str], dict[str, int]]:
    problems: list[str] = []
    events: list[str] = []
    page.on("console", lambda m: events.append(f"console {m.type}: {m.text}") if m.type == "error" else None)
    page.on("pageerror", lambda e: events.append(f"JavaScript exception: {e}"))
    page.on("requestfailed", lambda r: events.append(f"request failed: {r.url} ({r.failure})"))
    page.on("response", lambda r: events.append(f"HTTP {r.status}: {r.url}") if r.status >= 400 else None)
    page.on("request", lambda r: events.append(f"request leaves the site: {r.url}")
            if urlparse(r.url).scheme in ("http", "https") and not r.url.startswith(base) else None)
    if rel == "search.html":  # the search page is empty until it has a query: search for something
        page.goto(base + rel + "?q=" + SEARCH, wait_until="load")
        try:
            page.wait_for_selector("#search-results li", timeout=15_000)
        except Exception:
            problems.append(f"search for {SEARCH!r} finds nothing")
    else:
        page.goto(base + rel, wait_until="load")
    images = page.evaluate(IMAGES_LOADED)
    problems += [f"image does not load: {src}" for src, width in images if width == 0]
    text = page.evaluate(MAIN_TEXT)
    if len(text) < MIN_TEXT:
        problems.append(f"empty page: {len(text)} characters of main text")
    n_math, rendered, errors = page.evaluate(MATH)
    if n_math and not rendered:
        problems.append(f"math not rendered: {n_math} math elements, no MathJax output")
    if errors:
        problems.append(f"{errors} math expressions rendered as errors")
    hrefs = page.evaluate("() => Array.from(document.querySelectorAll('a[href]')).map(a => a.href)")
    n_links = 0
    for href in hrefs:
        target, frag = link_target(root, base, href)
        if target is None:
            continue
        n_links += 1
        if not target.is_file():
            problems.append(f"broken link: {href}")
        elif frag and target.suffix == ".html" and unquote(frag) not in anchors(target):
            problems.append(f"broken anchor: {href}")
    if shots is not None and rel in SCREENSHOT_PAGES:
        page.screenshot(path=str(shots / f"{SCREENSHOT_PAGES[rel]}.png"), full_page=False)
    page.wait_for_timeout(50)  # late console messages
    problems += events
    problems = list(dict.fromkeys(problems))  # a link used twice is one problem
    return problems, {"images": len(images), "links": n_links, "math": n_math}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("site", nargs="?", default=str(Path(__file__).parent / "_build" / "html"))
    ap.add_argument("--chromium", default="/usr/bin/chromium", help="the browser executable (default /usr/bin/chromium)")
    ap.add_argument("--screenshots", metavar="DIR", help="save screenshots of the index, model, gallery and report pages")
    args = ap.parse_args(argv)
    root = Path(args.site).resolve()
    if not (root / "index.html").is_file():
        print(f"check_site: no built site in {root} (run sphinx-build first)", file=sys.stderr)
        return 2
    shots = Path(args.screenshots) if args.screenshots else None
    if shots is not None:
        shots.mkdir(parents=True, exist_ok=True)
    from playwright.sync_api import sync_playwright

    t0 = time.perf_counter()
    server, base = serve(root)
    pages = pages_of(root)
    failures: dict[str, list[str]] = {}
    totals = {"images": 0, "links": 0, "math": 0}
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=args.chromium, args=["--no-sandbox"])
            context = browser.new_context(viewport={"width": 1280, "height": 900})
            for rel in pages:
                page = context.new_page()
                try:
                    problems, counts = check_page(page, root, base, rel, shots)
                except Exception as exc:  # a page that cannot even be loaded
                    problems, counts = [f"could not check: {exc}"], {}
                finally:
                    page.close()
                for k, v in counts.items():
                    totals[k] += v
                if problems:
                    failures[rel] = problems
            browser.close()
    finally:
        server.shutdown()
    for rel, problems in failures.items():
        for p in problems:
            print(f"FAIL {rel}: {p}")
    n_bad = sum(len(p) for p in failures.values())
    print(f"check_site: {len(pages)} pages, {totals['links']} internal links, {totals['images']} images, "
          f"{totals['math']} math elements checked in {time.perf_counter() - t0:.0f} s: "
          f"{n_bad} problems")
    print(f"pages: {len(pages) - len(failures)} passed, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
