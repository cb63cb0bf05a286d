"""Tests of the build tools: the offline check must catch what a reader would need the network for."""

import importlib.util
from pathlib import Path

import pytest

spec = importlib.util.spec_from_file_location("check_offline", Path(__file__).parents[1] / "tools" / "check_offline.py")
check_offline = importlib.util.module_from_spec(spec)
spec.loader.exec_module(check_offline)


def book(tmp_path, page, css=""):
    (tmp_path / "_static" / "mathjax").mkdir(parents=True)
    (tmp_path / "_static" / "mathjax" / "tex-chtml.js").write_text("/* mathjax */")
    (tmp_path / "index.html").write_text(page)
    (tmp_path / "_static" / "style.css").write_text(css)
    return tmp_path


def test_local_book_passes(tmp_path):
    page = '<script src="_static/mathjax/tex-chtml.js"></script><div class="math">x</div><a href="https://example.org">a link</a>'
    assert check_offline.main(book(tmp_path, page)) == 0


@pytest.mark.parametrize("page, css", [
    ('<script src="https://cdn.example.org/mathjax.js"></script>', ""),
    ('<link rel="stylesheet" href="//fonts.example.org/x.css">', ""),
    ("<p>ok</p>", "@font-face { src: url(https://fonts.example.org/f.woff2) }"),
    ('<div class="math">x</div>', ""),  # math without the local MathJax
])
def test_external_dependencies_fail(tmp_path, page, css):
    assert check_offline.main(book(tmp_path, page, css)) == 1
