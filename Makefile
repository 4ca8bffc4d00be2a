# VibroDrive: `make test` and `make reproduce` set everything up on a fresh machine.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
FMU := build/VibroDrive_ThreeModuleSystem.fmu
FMU3 := build/VibroDrive_ThreeModuleSystem-fmi3.fmu
PAYLOAD := build/TowedPayload.fmu
FMU_SOURCES := $(wildcard fmu_build/src/*.c fmu_build/src/*.h) fmu_build/build.py fmu_build/model_description.py fmu_build/documentation.py

.PHONY: help venv fmu cross-check test reproduce reproduce-quick design check-modelica fmu-omc bench dist dist-check mutation fuzz sanitizers clean

help:
	@echo "make test             set up .venv, build the FMU, run the test suite"
	@echo "make reproduce        set up, then reproduce the paper's figures and numbers into results/"
	@echo "make reproduce-quick  the same on coarser grids (about a minute)"
	@echo "make fmu              build $(FMU), $(FMU3) and $(PAYLOAD)"
	@echo "make design           the design study beyond the paper into results/BEYOND.md (issue 10)"
	@echo "make check-modelica   compile and simulate the Modelica package with rumoca"
	@echo "make fmu-omc          export the FMU from the Modelica source with OpenModelica (needs omc)"
	@echo "make bench            speed benchmarks into results/bench.md"
	@echo "make dist             sdist and wheel (FMU inside) into dist/"
	@echo "make dist-check       install the wheel with all dependencies into a fresh venv and run it elsewhere"
	@echo "make fuzz             API fuzzing under ASan/UBSan (10^4 sequences), valgrind, long runs: results/robustness.md"
	@echo "make cross-check      FMI cross-check layout of the FMUs in build/cross-check/, validated (results/cross-check.md)"
	@echo "make mutation         mutation campaign (planted C/Python bugs + mutmut) into results/mutation.md"

$(VENV)/.installed: pyproject.toml
	@# ecospy (a co-simulation master of the tests) links against Debian's libtbb12
	@ldconfig -p | grep -q 'libtbb\.so\.12' || { echo "installing libtbb12 (needed by ecospy)"; \
	  apt-get install -y -qq libtbb12 >/dev/null 2>&1 || { apt-get update -qq && apt-get install -y -qq libtbb12; }; }
	@$(MAKE) --no-print-directory sanitizers
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $@

venv: $(VENV)/.installed

$(FMU): $(VENV)/.installed $(FMU_SOURCES)
	$(PY) fmu_build/build.py --out $(FMU)

# build.py writes both FMUs; this rule only rebuilds a deleted FMI 3 one
$(FMU3): $(FMU)
	@test -f $@ || $(PY) fmu_build/build.py --out $(FMU)

# the towed payload of the co-simulation example (vibrodrive.coupling)
$(PAYLOAD): $(VENV)/.installed fmu_build/payload/payload.c fmu_build/payload/build_payload.py fmu_build/documentation.py
	$(PY) fmu_build/payload/build_payload.py --out $(PAYLOAD)

fmu: $(FMU) $(FMU3) $(PAYLOAD)

# the fuzz harness (tests/test_robustness.py, make fuzz) links gcc's ASan and UBSan
# runtimes (Debian: libasan8, libubsan1, normally pulled in by gcc-12) and uses valgrind
sanitizers:
	@echo 'int main(void){return 0;}' | gcc -x c -fsanitize=address,undefined -o /tmp/vibrodrive-san-check - 2>/dev/null \
	  && /tmp/vibrodrive-san-check || { echo "installing libasan8 libubsan1 (needed by the fuzz harness)"; \
	  apt-get install -y -qq libasan8 libubsan1 >/dev/null 2>&1 || { apt-get update -qq && apt-get install -y -qq libasan8 libubsan1; }; }
	@command -v valgrind >/dev/null || { echo "installing valgrind"; apt-get install -y -qq valgrind >/dev/null 2>&1 \
	  || { apt-get update -qq && apt-get install -y -qq valgrind; }; }

fuzz: $(FMU)
	$(PY) fmu_build/fuzz.py --sequences 10000 --out results/robustness.md

test: $(FMU) $(FMU3) $(PAYLOAD)
	$(PY) -m pytest -q

reproduce: $(FMU) $(PAYLOAD)
	$(PY) -m vibrodrive.paper.fang_xu_2012
	$(PY) -m vibrodrive.coupling

reproduce-quick: $(FMU) $(PAYLOAD)
	$(PY) -m vibrodrive.paper.fang_xu_2012 --quick
	$(PY) -m vibrodrive.coupling --quick

design: $(FMU)
	$(PY) -m vibrodrive.design.report

check-modelica: $(VENV)/.installed
	$(PY) -m vibrodrive.modelica --check

fmu-omc:
	bash fmu_build/omc_export.sh

cross-check: $(FMU)
	$(PY) fmu_build/cross_check.py

bench: $(FMU)
	$(PY) benchmarks/bench.py --out results/bench.md

dist: $(VENV)/.installed
	rm -rf dist
	$(PY) -m build --outdir dist .

# the full check of what test_packaging.py does with borrowed dependencies
dist-check: dist
	rm -rf build/dist-check && $(PYTHON) -m venv build/dist-check/venv
	build/dist-check/venv/bin/pip install --quiet dist/*.whl
	cd build/dist-check && venv/bin/vibrodrive steady --k 0.25 --phi 0 0 3.1 --json
$(VENV)/.mutation: $(VENV)/.installed
	$(PY) -m pip install --quiet -e '.[test,mutation]'
	touch $@

mutation: $(FMU) $(VENV)/.mutation
	$(PY) mutation/run.py --jobs 2 --out results/mutation.md

clean:
	rm -rf build dist
