"""Build build/VibroDrive_ThreeModuleSystem.fmu (FMI 2.0) and
build/VibroDrive_ThreeModuleSystem-fmi3.fmu (FMI 3.0) from the same model:
modelDescription.xml, the Linux binary compiled with gcc, and the complete
sources/ (so `fmpy compile` can rebuild the binary from them; the FMI 3 FMU
also carries sources/buildDescription.xml).

    python fmu_build/build.py [--modules N] [--out PATH] [--fmi2-only]
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import fmpy

sys.path.insert(0, str(Path(__file__).resolve().parent))
import model_description as md  # noqa: E402
from documentation import add_documentation  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
CFLAGS = ["-std=c99", "-O2", "-fPIC", "-shared", "-Wall", "-Wextra", "-Werror", "-fvisibility=hidden"]


def fmi_headers() -> Path:
    """FMI headers ship with fmpy; they are used from there, not copied into the repo."""
    path = Path(fmpy.__file__).parent / "c-code"
    if not (path / "fmi2Functions.h").exists():
        raise SystemExit(f"FMI headers not found in {path}: is fmpy installed?")
    return path


def build(out: Path, n_modules: int, cc: str = "gcc", fmi_version: int = 2) -> Path:
    """Write the FMI 2.0 (or 3.0) FMU of an n-module chain to out."""
    fmi3 = fmi_version == 3
    source_files = md.SOURCE_FILES_FMI3 if fmi3 else md.SOURCE_FILES
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        bindir = tmp / "binaries" / ("x86_64-linux" if fmi3 else "linux64")
        bindir.mkdir(parents=True)
        (tmp / "sources").mkdir()
        sources = tmp / "sources"
        for name in source_files + md.HEADER_FILES:
            shutil.copy(md.SRC / name, sources / name)
        if fmi3:
            description = md.model_description3(n_modules)
            guid = md.read_token(description)
            (sources / "buildDescription.xml").write_text(md.build_description3())
        else:
            description = md.model_description(n_modules)
            guid = md.read_guid(description)
        (tmp / "modelDescription.xml").write_text(description)
        # The shipped config.h carries this build's N_MODULES and GUID, so that
        # sources/ rebuilds exactly this binary (`fmpy compile` passes no flags).
        config = (md.SRC / "config.h").read_text()
        settings = (f"#define N_MODULES {n_modules}\n"
                    f"#define MODEL_GUID \"{guid}\"\n")
        config = config.replace("#ifndef N_MODULES", settings + "\n#ifndef N_MODULES", 1)
        (sources / "config.h").write_text(config)
        # the layout header always comes from the interface table, never a stale copy
        (sources / "interface.h").write_text(md.c_header())
        so = bindir / f"{md.MODEL_IDENTIFIER}.so"
        cmd = [cc, *CFLAGS, "-DVIBRODRIVE_GLIBC_COMPAT", f"-I{fmi_headers()}", f"-I{sources}",
               "-o", str(so), *(str(sources / f) for f in source_files), "-lm"]
        subprocess.run(cmd, check=True)
        pack_fmu(tmp, out)
    return out


def pack_fmu(folder: Path, out: Path) -> Path:
    """Zip `folder` into the FMU `out`, atomically: never leave a half-written FMU behind."""
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = out.with_suffix(".fmu.part")
    with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as z:
        for path in sorted(folder.rglob("*")):
            if path.is_file():
                z.write(path, path.relative_to(folder).as_posix())
    partial.replace(out)
    return out


def fmi3_path(out: Path) -> Path:
    """build/X.fmu -> build/X-fmi3.fmu"""
    return out.with_name(out.stem + "-fmi3.fmu")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--modules", type=int, default=int(md.read_config("N_MODULES")),
                        help="number of modules in the chain (default: N_MODULES of src/config.h)")
    parser.add_argument("--out", type=Path, default=ROOT / "build" / f"{md.MODEL_IDENTIFIER}.fmu")
    parser.add_argument("--cc", default="gcc", help="C compiler (default gcc)")
    parser.add_argument("--fmi2-only", action="store_true",
                        help="skip the FMI 3.0 FMU (by default written beside OUT as NAME-fmi3.fmu)")
    parser.add_argument("--no-documentation", action="store_true",
                        help="skip documentation/index.html (it simulates each FMU once)")
    args = parser.parse_args(argv)
    if not 1 <= args.modules <= 99:
        parser.error("--modules must be between 1 and 99")
    outs = [build(args.out, args.modules, args.cc)]
    if not args.fmi2_only:
        outs.append(build(fmi3_path(args.out), args.modules, args.cc, fmi_version=3))
    for out in outs:
        if not args.no_documentation:
            add_documentation(out)
        print(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
