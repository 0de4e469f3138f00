"""Every relative Markdown link in the documents points at a file or folder of the repository."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

#: the documents whose links are checked
DOCUMENTS = sorted({REPO / "README.md", REPO / "CONTRIBUTING.md", *REPO.glob("docs/*.md"),
                    *REPO.glob("benchmarks/*.md"), *REPO.glob("examples/**/README.md")})

_FENCE = re.compile(r"^(```|~~~).*?^\1", re.S | re.M)
_CODE = re.compile(r"`[^`\n]*`")
_LINK = re.compile(r"!?\[[^\]\n]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
_EXTERNAL = re.compile(r"^(?:[a-z][a-z0-9+.-]*:|//|#)", re.I)


def relative_links(text: str) -> list[str]:
    """Targets of the Markdown links (and images) outside code that name a path, without fragments."""
    prose = _CODE.sub("", _FENCE.sub("", text))
    targets = (m.group(1) for m in _LINK.finditer(prose))
    return [t.split("#", 1)[0] for t in targets if not _EXTERNAL.match(t)]


def test_the_link_finder_sees_links_and_skips_code_and_urls():
    text = ("[a](docs/a.md) ![b](img/b.png \"t\") [c](https://x.org) [d](#anchor) [e](f.md#part)\n"
            "`[g](not/a/link.md)`\n```\n[h](inside/fence.md)\n```\n")
    assert relative_links(text) == ["docs/a.md", "img/b.png", "f.md"]


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: str(p.relative_to(REPO)))
def test_relative_links_resolve_inside_the_repository(document):
    broken = []
    for target in relative_links(document.read_text(encoding="utf-8")):
        resolved = (document.parent / target).resolve()
        if not resolved.is_relative_to(REPO) or not resolved.exists():
            broken.append(target)
    assert not broken, f"{document.relative_to(REPO)}: links to missing files: {', '.join(broken)}"
