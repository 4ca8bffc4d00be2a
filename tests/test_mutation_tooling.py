"""The mutation campaign's own tooling (mutation/): what `make mutation` relies on
before it runs for an hour - every planted snippet still in its file exactly once, the
arguments keyed by mutants that exist - and the report's arithmetic."""
import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _load(name):
    spec = importlib.util.spec_from_file_location(f"mutation_{name}", ROOT / "mutation" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


run = _load("run")


def test_every_planted_snippet_occurs_once_in_its_file():
    """A source edit that moves a planted mutant's snippet shows here, not an hour into
    `make mutation` (run.py refuses to start then)."""
    for m in run.MUTANTS:
        assert (ROOT / m.file).read_text().count(m.original) == 1, f"{m.id}: retarget it in mutation/planted.py"
        assert m.replacement != m.original


def test_percentages_are_rounded_down():
    # 2891 of 2892 must not read 100.0 %: something is still missing
    assert run._percent(2891, 2892) == "99.9"
    assert run._percent(2892, 2892) == "100.0"
    assert run._percent(1, 3) == "33.3" and run._percent(2, 3) == "66.6"
    assert run._percent(0, 0) == "0.0"


def test_arguments_name_mutants_of_the_campaign():
    """Each argument is keyed by a planted id or a mutmut name of a mutated module, and no
    mutant is both argued equivalent and listed as an open gap."""
    planted = {m.id for m in run.MUTANTS}
    modules = {"vibrodrive." + m.replace("/", ".") for m in run.MUTMUT_MODULES}
    for name in [*run.EQUIVALENT, *run.NOT_EQUIVALENT]:
        assert name in planted or (name.rsplit(".", 1)[0] in modules and "__mutmut_" in name), name
    assert not set(run.EQUIVALENT) & set(run.NOT_EQUIVALENT)
