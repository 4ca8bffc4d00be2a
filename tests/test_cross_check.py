"""`make cross-check`: the FMI cross-check layout, validated; a wrong reference is caught."""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fmu_build"))
import cross_check  # noqa: E402


def test_cross_check_layout_validates_and_catches_a_wrong_reference(fmu_path, fmu3_path, tmp_path):
    report = tmp_path / "cross-check.md"
    args = ["--out", str(tmp_path / "xc"), "--report", str(report), str(fmu_path), str(fmu3_path)]
    assert cross_check.main(args) == 0
    dirs = sorted((tmp_path / "xc" / "fmus").glob("*/*/*/VibroDrive/*/*"))
    assert [d.parts[-6:-3] for d in dirs] == [("2.0", "cs", "linux64"), ("2.0", "me", "linux64"),
                                              ("3.0", "cs", "x86_64-linux"), ("3.0", "me", "x86_64-linux")]
    assert report.read_text().count("| passed |") == 4
    for d in dirs:
        names = {p.name for p in d.iterdir()}
        assert {f"{d.name}.fmu", f"{d.name}_ref.csv", f"{d.name}_ref.opt", "ReadMe.txt"} <= names
        # FMI 2: the input table, module 3's drive pulse that changes the gait (FMI 3 has
        # the inputs as arrays, which fmpy's input tables do not address by element)
        assert (f"{d.name}_in.csv" in names) == (d.parts[-6] == "2.0")
    ref = dirs[0] / f"{dirs[0].name}_ref.csv"
    lines = ref.read_text().splitlines()
    header = lines[0].split(",")
    col = header.index('"V"') if '"V"' in header else header.index("V")
    rows = [line.split(",") for line in lines[1:]]
    for r in rows:
        r[col] = repr(float(r[col]) * (1 + 1e-5))   # fmpy's own band would let even 2 V pass
    ref.write_text("\n".join([lines[0]] + [",".join(r) for r in rows]) + "\n")
    problems = cross_check.check(dirs[0])
    assert problems and "V" in problems[-1]
    assert np.isfinite(float(rows[-1][col]))
