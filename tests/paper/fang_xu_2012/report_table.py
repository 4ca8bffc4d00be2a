"""Reading the claims table of a REPORT.md (shared by the paper's tests)."""
import re

CELL = re.compile(r"(?<!\\)\|")


def verdicts(text: str) -> dict:
    """claim id -> "agreed" / "disagreed", in the table's order."""
    out = {}
    for line in text.splitlines():
        if line.startswith("| ") and "**" in line:
            cells = [c.strip() for c in CELL.split(line)[1:-1]]
            verdict = next(c for c in cells if c in ("**agreed**", "**disagreed**"))
            out[cells[0]] = verdict.strip("*")
    return out
