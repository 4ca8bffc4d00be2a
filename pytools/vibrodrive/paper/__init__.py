"""Reproductions of published work with the library; each paper is a subpackage."""
