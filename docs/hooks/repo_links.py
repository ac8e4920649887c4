"""MkDocs hook: the pages' repository-relative links work in the site too.

The pages under ``docs/`` are also read on GitHub, so they link other files of the repository
relative to their own place (``../benchmarks/results/full/bars.png``, ``../README.md#tasks``).
This hook

* adds every such file that is not a Markdown page to the site at its repository path
  (``benchmarks/results/full/bars.png``) and points the link there;
* points links to the README at the home page (``index.md``), which holds the README's sections;
* fills each ``<!-- readme: TITLE -->`` line of a page with the README's ``## TITLE`` section
  (heading excluded), its links rewritten from the repository root to the page.

A link to a file that does not exist is left as it is, so that MkDocs reports it (and
``--strict`` fails).
"""

from __future__ import annotations

import posixpath
import re
from pathlib import Path

from mkdocs.exceptions import PluginError
from mkdocs.structure.files import File, Files

# [text](target) and ![alt](target); the target ends at whitespace or ")".
LINK = re.compile(r"(\]\()([^)\s]+)")
README_SECTION = re.compile(r"^<!-- readme: (.+?) -->$", re.MULTILINE)
SCHEME = re.compile(r"^[a-zA-Z][a-zA-Z0-9+.-]*:")
HOME = "index.md"


def _roots(config) -> tuple[Path, Path]:
    return Path(config.config_file_path).resolve().parent, Path(config.docs_dir).resolve()


def _outside_target(target: str, base: Path, repo: Path, docs: Path) -> tuple[str, str] | None:
    """``(kind, path)`` for a link ``target`` written in a file in folder ``base``: ``("docs", uri)``
    for a page or file under docs/, ``("repo", path)`` for another file of the repository (path
    relative to the repository root), ``("readme", "")`` for the README; None for anything else
    (a URL, an anchor, a missing file)."""
    if SCHEME.match(target) or target.startswith(("#", "/")):
        return None
    path = (base / target.split("#", 1)[0]).resolve()
    if not path.is_file() or not path.is_relative_to(repo):
        return None
    if path.is_relative_to(docs):
        return "docs", path.relative_to(docs).as_posix()
    if path == repo / "README.md":
        return "readme", ""
    if path.suffix == ".md":
        return None
    return "repo", path.relative_to(repo).as_posix()


def _rewrite(markdown: str, base: Path, page_uri: str, repo: Path, docs: Path) -> str:
    """``markdown``'s links, written from folder ``base``, made relative to the page ``page_uri``."""
    page_dir = posixpath.dirname(page_uri)

    def replace(match: re.Match) -> str:
        target = match.group(2)
        found = _outside_target(target, base, repo, docs)
        if found is None:
            return match.group(0)
        kind, uri = found
        fragment = "#" + target.split("#", 1)[1] if "#" in target else ""
        uri = HOME if kind == "readme" else uri
        return match.group(1) + posixpath.relpath(uri, page_dir or ".") + fragment

    return LINK.sub(replace, markdown)


def readme_section(readme: str, title: str) -> str:
    """The body of the README's ``## title`` section (up to the next ``## `` heading)."""
    match = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", readme, re.MULTILINE | re.DOTALL)
    if match is None:
        raise PluginError(f"repo_links: README.md has no section '## {title}'")
    return match.group(1).strip("\n")


def on_files(files: Files, config) -> Files:
    """Add the repository files (outside docs/) that the pages link to."""
    repo, docs = _roots(config)
    wanted: set[str] = set()
    for page in files.documentation_pages():
        source = Path(page.abs_src_path)
        text = source.read_text(encoding="utf-8")
        texts = [(text, source.parent)]
        titles = README_SECTION.findall(text)
        if titles:
            readme = (repo / "README.md").read_text(encoding="utf-8")
            texts += [(readme_section(readme, title), repo) for title in titles]
        for text, base in texts:
            for match in LINK.finditer(text):
                found = _outside_target(match.group(2), base, repo, docs)
                if found is not None and found[0] == "repo":
                    wanted.add(found[1])
    for path in sorted(wanted):
        if files.get_file_from_path(path) is None:
            files.append(File(path, str(repo), config.site_dir, config.use_directory_urls))
    return files


def on_page_markdown(markdown: str, page, config, files: Files) -> str:
    repo, docs = _roots(config)
    page_uri = page.file.src_uri
    if README_SECTION.search(markdown):
        readme = (repo / "README.md").read_text(encoding="utf-8")
        markdown = README_SECTION.sub(
            lambda m: _rewrite(readme_section(readme, m.group(1)), repo, page_uri, repo, docs), markdown)
    if page.file.abs_src_path is None:  # a generated page links nothing outside docs/
        return markdown
    return _rewrite(markdown, Path(page.file.abs_src_path).parent, page_uri, repo, docs)
