"""The documentation site as a browser gets it: ``mkdocs build --strict`` once into a temporary
folder, then every built page's HTML is read for what renders badly although the build passes:

- a paragraph over 2,000 characters, or one with a line that starts as a list item (a list
  written without a blank line before it, which Markdown folds into the paragraph above);
- a runaway emphasis: ``r*``, ``s*`` or ``I*`` in prose open an ``<em>`` that the next ``*`` closes,
  so an emphasis that starts in the middle of a word, or one over 300 characters, fails;
- a reST literal marker (``Example::``) left at the end of a paragraph line, from a page or from a
  docstring rendered by mkdocstrings;
- a table that cannot scroll sideways: inside the theme's ``div.md-typeset__scrollwrap`` (its
  JavaScript adds it when the page loads) or on a page that links a stylesheet of the site whose
  rules give tables ``overflow-x: auto`` (docs/stylesheets/extra.css), so a six-column table
  scrolls instead of being clipped, with or without JavaScript;
- text in braces that the ``attr_list`` extension read as an element's attributes (a table cell
  ending in ``{0.03, 0.05, None}`` lost it and became ``<td 0.03_ 0.05_ none>``);
- a link within the site to a page or an anchor that the built site does not have (``mkdocs build
  --strict`` checks the pages a link names, not the anchors).

The checks are plain functions over an HTML string, and each one is shown to fail on a small
hand-made bad page.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from html import unescape
from html.parser import HTMLParser
from pathlib import Path
from posixpath import normpath
from urllib.parse import unquote

import pytest

ROOT = Path(__file__).resolve().parents[1]

MAX_PARAGRAPH = 2000
MAX_EMPHASIS = 300
EMPHASIS = {"em", "strong"}
LITERAL = {"code", "pre", "kbd", "samp", "script", "style"}
VOID = {
    "area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "param", "source",
    "track", "wbr",
}  # fmt: skip
# Attributes that stand alone in the theme's HTML; any other one without a value came from text in
# braces that attr_list took for attributes.
BOOLEAN_ATTRIBUTES = {
    "allowfullscreen", "async", "autofocus", "autoplay", "checked", "controls", "crossorigin",
    "data-md-scrollfix", "default", "defer", "disabled", "hidden", "inert", "itemscope", "loop",
    "multiple", "muted", "nomodule", "novalidate", "open", "playsinline", "readonly", "required",
    "reversed", "selected",
}  # fmt: skip
# A CSS rule (no nesting in a plain stylesheet; @media blocks are read rule by rule inside them).
_RULE = re.compile(r"([^{}]+)\{([^{}]*)\}")
_SCROLLS = re.compile(r"overflow(-x)?\s*:\s*(auto|scroll)")


def table_scroll_rules(css: str) -> list[str]:
    """The selectors in ``css`` that give a table (or the theme's table wrapper) a horizontal
    scroll."""
    css = re.sub(r"/\*.*?\*/", "", css, flags=re.DOTALL)
    return [
        selector.strip()
        for selector, body in _RULE.findall(css)
        if re.search(r"\btable\b|md-typeset__(scrollwrap|table)", selector) and _SCROLLS.search(body)
    ]


class _Page(HTMLParser):
    """Collects the text of every paragraph and emphasis, what precedes each emphasis, the
    stylesheets and whether each table sits in the theme's scroll wrapper."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.stack: list[tuple[str, set[str]]] = []
        self.paragraphs: list[dict] = []  # {"text": all text, "prose": text outside code}
        self.emphases: list[dict] = []  # {"tag", "text", "before": the text just before it}
        self.stylesheets: list[str] = []
        self.tables: list[bool] = []  # per table: inside div.md-typeset__scrollwrap
        self.stray_attributes: list[str] = []  # "<td 0.03_ 0.05_ none>"
        self._open_p: list[dict] = []
        self._open_em: list[dict] = []
        self._last_text = ""  # the text emitted last, at any depth (what an opening tag follows)

    def _in_literal(self) -> bool:
        return any(tag in LITERAL for tag, _ in self.stack)

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        attributes = dict(attrs)
        stray = [
            k for k, v in attrs
            if (v is None and k not in BOOLEAN_ATTRIBUTES) or not re.fullmatch(r"[a-z][a-z0-9_:.-]*", k)
        ]  # fmt: skip
        if stray:
            self.stray_attributes.append(f"<{tag} {' '.join(stray)}>")
        classes = set((attributes.get("class") or "").split())
        if tag == "link" and "stylesheet" in (attributes.get("rel") or "").split():
            self.stylesheets.append(attributes.get("href") or "")
        if tag == "table":
            self.tables.append(
                any(t == "div" and "md-typeset__scrollwrap" in c for t, c in self.stack)
            )
        if tag == "p":
            if self._open_p:  # HTML closes an open <p> at the next one
                self._close("p")
            self._open_p.append({"text": "", "prose": ""})
        if tag in EMPHASIS and not self._in_literal():
            self._open_em.append({"tag": tag, "text": "", "before": self._last_text})
        if tag not in VOID:
            self.stack.append((tag, classes))

    def handle_startendtag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.handle_starttag(tag, attrs)
        if tag not in VOID:
            self.handle_endtag(tag)

    def _close(self, tag: str) -> None:
        if tag == "p" and self._open_p:
            self.paragraphs.append(self._open_p.pop())
        elif tag in EMPHASIS:
            for i in range(len(self._open_em) - 1, -1, -1):
                if self._open_em[i]["tag"] == tag:
                    self.emphases.append(self._open_em.pop(i))
                    break

    def handle_endtag(self, tag: str) -> None:
        if tag in VOID:
            return
        if not any(t == tag for t, _ in self.stack):
            return  # a stray closing tag
        while self.stack:
            open_tag, _ = self.stack.pop()
            self._close(open_tag)
            if open_tag == tag:
                break
        if tag in ("div", "li", "td", "th", "blockquote", "section", "article") and self._open_p:
            self._close("p")

    def handle_data(self, data: str) -> None:
        literal = self._in_literal()
        for paragraph in self._open_p:
            paragraph["text"] += data
            if not literal:
                paragraph["prose"] += data
        for emphasis in self._open_em:
            emphasis["text"] += data
        if data:
            self._last_text = data

    def close(self) -> None:
        super().close()
        while self._open_p:
            self._close("p")
        while self._open_em:
            self.emphases.append(self._open_em.pop())


def _short(text: str, width: int = 90) -> str:
    text = " ".join(text.split())
    return text if len(text) <= width else text[: width - 3] + "..."


def check_page(html: str, stylesheets: dict[str, str] | None = None) -> list[str]:
    """What renders badly on one built page. ``stylesheets`` maps a stylesheet's href, as the page
    writes it, to its CSS (the built site's stylesheets, the theme's among them)."""
    page = _Page()
    page.feed(html)
    page.close()
    problems = []
    for paragraph in page.paragraphs:
        if len(paragraph["text"]) > MAX_PARAGRAPH:
            problems.append(
                f"a paragraph of {len(paragraph['text'])} characters (a list without a blank line "
                f"before it?): {_short(paragraph['text'])!r}"
            )
        for line in paragraph["text"].splitlines()[1:]:
            if re.match(r"\s*([-*+]|\d+[.)])\s+\S", line):
                problems.append(
                    f"a list item folded into a paragraph (no blank line before the list?): {_short(line)!r}"
                )
                break
        for line in paragraph["prose"].splitlines():
            if re.search(r"\S::\s*$", line):
                problems.append(f"a reST literal marker '::' shown as text: {_short(line)!r}")
    for emphasis in page.emphases:
        text, tag = emphasis["text"], emphasis["tag"]
        if len(text) > MAX_EMPHASIS:
            problems.append(
                f"an <{tag}> of {len(text)} characters (a '*' or '_' in prose opened it?): "
                f"{_short(emphasis['before'][-20:] + '*' + text)!r}"
            )
        elif re.search(r"[A-Za-z0-9]\Z", emphasis["before"]) and text[:1].strip():
            problems.append(
                f"an <{tag}> that starts inside a word, after "
                f"{emphasis['before'][-12:]!r} (a symbol like r* written without backticks?): "
                f"{_short(text)!r}"
            )
    for element in page.stray_attributes:
        problems.append(f"text in braces read as attributes, {element} (write it as code: `{{...}}`)")
    if page.tables and not all(page.tables):
        scrolling = [href for href in page.stylesheets if table_scroll_rules((stylesheets or {}).get(href, ""))]
        if not scrolling:
            problems.append(
                f"{page.tables.count(False)} table(s) outside div.md-typeset__scrollwrap and no "
                "linked stylesheet of the site gives tables overflow-x: auto (docs/stylesheets/extra.css)"
            )
    return problems


def broken_links(site: Path) -> list[str]:
    """Every ``<a href>`` within the built site whose page or ``#anchor`` the site lacks."""
    ids: dict[Path, set[str]] = {}

    def ids_of(path: Path) -> set[str]:
        if path not in ids:
            ids[path] = set(re.findall(r'\sid="([^"]+)"', path.read_text("utf-8")))
        return ids[path]

    problems = []
    for page in sorted(site.rglob("*.html")):
        for href in re.findall(r'<a\s[^>]*?href="([^"]*)"', page.read_text("utf-8")):
            href = unescape(href)
            if re.match(r"[a-z][a-z0-9+.-]*:|//", href):
                continue  # another site, mailto:, ...
            path, _, anchor = href.partition("#")
            path = unquote(path.split("?")[0])
            if path.startswith("/"):  # the site's root (404.html's links)
                target = (site / path.lstrip("/")).resolve()
            else:
                target = (page.parent / path).resolve() if path else page.resolve()
            if target.is_dir():
                target = target / "index.html"
            where = page.relative_to(site).as_posix()
            if not target.is_file():
                problems.append(f"{where}: a link to {href!r}, a page the site does not have")
            elif anchor and target.suffix == ".html" and unquote(anchor) not in ids_of(target):
                problems.append(f"{where}: a link to {href!r}, an anchor its page does not have")
    return problems


def _stylesheets_of(page: Path, site: Path) -> dict[str, str]:
    """The site's own stylesheets that ``page`` links, by the href it writes."""
    found = {}
    for href in re.findall(r'<link[^>]+rel="stylesheet"[^>]*href="([^"]+)"', page.read_text("utf-8")):
        if "://" in href or href.startswith("//"):
            continue
        target = site / normpath((page.parent.relative_to(site) / href.split("?")[0]).as_posix())
        if target.is_file() and site in target.resolve().parents:
            found[href] = target.read_text("utf-8")
    return found


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("site")
    mkdocs = Path(sys.executable).with_name("mkdocs")
    command = [str(mkdocs)] if mkdocs.exists() else [sys.executable, "-m", "mkdocs"]
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1", "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    done = subprocess.run(
        [*command, "build", "--strict", "--site-dir", str(out)],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert done.returncode == 0, f"mkdocs build --strict failed:\n{done.stdout}\n{done.stderr}"
    return out


def _pages(site: Path) -> list[Path]:
    return sorted(site.rglob("*.html"))


# The API reference: mkdocstrings renders the code's docstrings (controller, environments,
# evaluation, sweeps), and docs/hooks/ writes the task keywords and settings from the code. What
# renders badly there is fixed in the Python source, not on a page.
FROM_THE_CODE = "reference/"


def _problems(site: Path, from_the_code: bool) -> list[str]:
    problems = []
    for page in _pages(site):
        name = page.relative_to(site).as_posix()
        if name.startswith(FROM_THE_CODE) == from_the_code:
            problems += [f"{name}: {p}" for p in check_page(page.read_text("utf-8"), _stylesheets_of(page, site))]
    return problems


def test_the_site_has_every_page(site: Path) -> None:
    names = {p.relative_to(site).as_posix() for p in _pages(site)}
    for page in ("index.html", "environments/index.html", "controller/index.html",
                 "evaluation/index.html", "results/index.html", "reference/settings/index.html"):  # fmt: skip
        assert page in names


def test_every_written_page_renders_its_lists_symbols_tables_and_literals(site: Path) -> None:
    problems = _problems(site, from_the_code=False)
    assert problems == [], "\n".join(problems)


def test_every_page_from_the_code_renders_its_lists_symbols_tables_and_literals(site: Path) -> None:
    problems = _problems(site, from_the_code=True)
    assert problems == [], "fix these in the docstrings they come from:\n" + "\n".join(problems)


def test_every_link_within_the_site_resolves(site: Path) -> None:
    problems = broken_links(site)
    assert problems == [], "\n".join(problems)


def test_the_site_stylesheet_makes_tables_scroll(site: Path) -> None:
    css = site / "stylesheets" / "extra.css"
    assert css.is_file()
    assert table_scroll_rules(css.read_text("utf-8"))
    for page in ("index.html", "results/index.html", "reference/settings/index.html"):
        assert "stylesheets/extra.css" in " ".join(_stylesheets_of(site / page, site))


# The checks fail on the faults they are for.
_HEAD = '<html><head><link rel="stylesheet" href="extra.css"></head><body><article class="md-typeset">'
_TAIL = "</article></body></html>"
_SCROLL_CSS = {"extra.css": ".md-typeset table:not([class]) { overflow-x: auto; }"}


def _page(body: str) -> str:
    return _HEAD + body + _TAIL


def test_a_good_page_passes() -> None:
    body = (
        "<p>Gains: <code>r*</code> and <em>short</em> emphasis, <strong>Note</strong>.</p>"
        "<ul><li>one</li><li>two</li></ul><p>Example:</p><pre><code>x = 1  # a::b::\n</code></pre>"
        "<table><tr><td>a</td></tr></table>"
    )
    assert check_page(_page(body), _SCROLL_CSS) == []


def test_a_list_folded_into_a_paragraph_fails() -> None:
    (problem,) = check_page(_page("<p>Common contract:\n- one item\n- another</p>"), _SCROLL_CSS)
    assert "a list item folded" in problem
    (problem,) = check_page(_page("<p>" + "a sentence that goes on. " * 90 + "</p>"), _SCROLL_CSS)
    assert "a paragraph of 2250 characters" in problem


@pytest.mark.parametrize(
    "body",
    [
        "<p>the goal positions r<em>, and later I</em> the image</p>",  # r* ... I*
        "<p>s<strong>trong</strong></p>",
        "<p>a star " + "<em>" + "runs on " * 50 + "</em></p>",
    ],
)
def test_a_runaway_or_mid_word_emphasis_fails(body: str) -> None:
    (problem,) = check_page(_page(body), _SCROLL_CSS)
    assert problem.startswith(("an <em>", "an <strong>"))


def test_a_rest_literal_marker_fails() -> None:
    (problem,) = check_page(_page("<p>Example::</p><pre><code>f(1)</code></pre>"), _SCROLL_CSS)
    assert "'::'" in problem


def test_braces_read_as_attributes_fail() -> None:
    (problem,) = check_page(_page("<table><tr><td 0.03_ 0.05_ none>among 0.1-0.3 /</td></tr></table>"), _SCROLL_CSS)
    assert "<td 0.03_ 0.05_ none>" in problem
    assert check_page(_page('<p><input type="checkbox" checked hidden>text</p>'), _SCROLL_CSS) == []


def test_a_table_that_cannot_scroll_fails() -> None:
    table = "<table><tr><td>a</td><td>b</td></tr></table>"
    assert "table(s)" in check_page(_page(table), {})[0]
    assert "table(s)" in check_page(_page(table), {"extra.css": "table { color: red }"})[0]
    wrapped = f'<div class="md-typeset__scrollwrap"><div class="md-typeset__table">{table}</div></div>'
    assert check_page(_page(wrapped), {}) == []
    assert check_page(_page(table), _SCROLL_CSS) == []


def test_a_broken_link_fails(tmp_path: Path) -> None:
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "index.html").write_text('<h2 id="here">Here</h2><a href="#here">ok</a>')
    (tmp_path / "index.html").write_text(
        '<a href="a/#here">ok</a><a href="a/">ok</a><a href="https://example.org/#x">elsewhere</a>'
        '<a href="a/#gone">anchor</a><a href="b/">page</a><a href="#top">this page</a>'
    )
    problems = broken_links(tmp_path)
    assert len(problems) == 3, problems
    assert "'a/#gone', an anchor" in problems[0] and "'b/', a page" in problems[1] and "'#top'" in problems[2]
