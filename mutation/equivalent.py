"""Mutants that survive because they cannot change any result, each with the argument.

Keys are planted mutant ids (mutation/planted.py) or mutmut mutant names; a survivor
without an entry here is reported as a gap in the tests."""

EQUIVALENT: dict[str, str] = {}
