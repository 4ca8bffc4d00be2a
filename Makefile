# VibroDrive: `make test` and `make reproduce` set everything up on a fresh machine.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
FMU := build/VibroDrive_ThreeModuleSystem.fmu
FMU_SOURCES := $(wildcard fmu_build/src/*.c fmu_build/src/*.h) fmu_build/build.py fmu_build/model_description.py

.PHONY: help venv fmu test reproduce reproduce-quick check-modelica fmu-omc bench mutation clean

help:
	@echo "make test             set up .venv, build the FMU, run the test suite"
	@echo "make reproduce        set up, then reproduce the paper's figures and numbers into results/"
	@echo "make reproduce-quick  the same on coarser grids (about a minute)"
	@echo "make fmu              build $(FMU)"
	@echo "make check-modelica   compile and simulate the Modelica package with rumoca"
	@echo "make fmu-omc          export the FMU from the Modelica source with OpenModelica (needs omc)"
	@echo "make bench            speed benchmarks into results/bench.md"
	@echo "make mutation         mutation campaign (planted C/Python bugs + mutmut) into results/mutation.md"

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $@

venv: $(VENV)/.installed

$(FMU): $(VENV)/.installed $(FMU_SOURCES)
	$(PY) fmu_build/build.py --out $(FMU)

fmu: $(FMU)

test: $(FMU)
	$(PY) -m pytest -q

reproduce: $(FMU)
	$(PY) -m vibrodrive.reproduce

reproduce-quick: $(FMU)
	$(PY) -m vibrodrive.reproduce --quick

check-modelica: $(VENV)/.installed
	$(PY) -m vibrodrive.modelica --check

fmu-omc:
	bash fmu_build/omc_export.sh

bench: $(FMU)
	$(PY) benchmarks/bench.py --out results/bench.md

$(VENV)/.mutation: $(VENV)/.installed
	$(PY) -m pip install --quiet -e '.[test,mutation]'
	touch $@

mutation: $(FMU) $(VENV)/.mutation
	$(PY) mutation/run.py --jobs 2 --out results/mutation.md

clean:
	rm -rf build
