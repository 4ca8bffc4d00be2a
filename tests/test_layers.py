"""The package's layers (issue 7): import-linter contracts in .importlinter, and every
import at the top of its file."""
import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "pytools" / "vibrodrive"
# Imports allowed inside functions: optional back-ends that most runs never use and that
# cost a noticeable start-up time in every CLI call and sweep worker.
LAZY = {("sweep.py", "distributed"), ("sweep.py", "distributed.diagnostics.plugin"),
        # the co-simulation masters are test extras, imported by the example that uses them
        ("coupling/payload.py", "ecospy.EcosSimulation"), ("coupling/payload.py", "libcosimpy.CosimExecution"),
        ("coupling/payload.py", "libcosimpy.CosimLogging"), ("coupling/payload.py", "libcosimpy.CosimObserver")}


def test_import_contracts_hold():
    lint = Path(sys.executable).parent / "lint-imports"
    config = ROOT / ".importlinter"
    proc = subprocess.run([str(lint), str(config)], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
    contracts = config.read_text().count("[importlinter:contract:")
    assert f"{contracts} kept, 0 broken" in proc.stdout, proc.stdout[-2000:]


def _nested_imports(path: Path):
    """(module imported, line) of every import statement below the module level."""
    tree = ast.parse(path.read_text(), str(path))
    top = set(map(id, tree.body))
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)) and id(node) not in top:
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or "."]
            for name in names:
                yield name, node.lineno


def test_imports_are_at_the_top_of_files():
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        found += [f"{rel}:{line} imports {name}" for name, line in _nested_imports(path)
                  if (rel, name) not in LAZY]
    assert not found, "imports inside functions:\n" + "\n".join(found)


def test_the_checker_sees_nested_imports(tmp_path):
    src = tmp_path / "m.py"
    src.write_text("import os\n\ndef f():\n    from . import x\n    import json\n")
    assert sorted(_nested_imports(src)) == [(".", 4), ("json", 5)]
