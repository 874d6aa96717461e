# Closed-loop YK identification toolchain. `make scenario` and `make test` work on a fresh clone.
SHELL   := /bin/bash
PYTHON  ?= python3
VENV    ?= .venv
PY      := $(VENV)/bin/python
S       ?= scenarios/paper.yaml
STAMP   := $(VENV)/.requirements-installed
# matplotlib's configuration and font cache in this checkout's venv, not in ~/.cache/matplotlib,
# which every checkout and every other program shares (one left listing only the system fonts
# made every figure warn "findfont: ... not found")
export MPLCONFIGDIR ?= $(abspath $(VENV))/matplotlib

.PHONY: venv scenario test fmu fmu-sources fmu-verify compiler bench bless sweep study clean

# The package itself, editable, with its extras; requirements.txt is the frozen lock (constraints).
$(STAMP): requirements.txt pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -q -c requirements.txt -e ".[test,dask,fmu-build]"
	$(PY) -m compileall -q -f --invalidation-mode checked-hash pyid    # (as pip compiles an installed copy)
	touch $@

venv: $(STAMP)

# The FMUs are committed; this rebuilds them only when missing (from the committed sources).
fmus/CSTR.fmu: | $(STAMP)
	$(PY) tools/fmu.py build

scenario: $(STAMP) fmus/CSTR.fmu
	$(PY) -m pyid run $(S)

test: $(STAMP)
	@$(PY) -m pytest -q --doctest-modules pyid tests; rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "make test: pytest collected no tests" >&2; exit 1; fi; exit $$rc

# --- FMU pipeline (see tools/fmu.py) -------------------------------------------------------
compiler: $(STAMP)
	@wheel=$$($(PY) tools/rumoca_wheel.py | tail -n 1) && test -f "$$wheel" && \
	$(VENV)/bin/pip install -q --no-deps "$$wheel"

fmu-sources: compiler
	$(PY) tools/fmu.py sources

fmu: $(STAMP)
	$(PY) tools/fmu.py build

fmu-verify: compiler
	@start=$$(date +%s); $(PY) tools/fmu.py verify-sources && $(PY) tools/fmu.py verify-controller; rc=$$?; \
	echo "fmu-verify: $$(( $$(date +%s) - start )) s"; exit $$rc

# Deliberately update the golden results: make bless S=scenarios/paper.yaml REASON="why"
bless: $(STAMP)
	@if [ -z "$(REASON)" ]; then echo 'make bless needs REASON="why the results change"' >&2; exit 2; fi
	$(PY) -m pyid bless $(S) --reason "$(REASON)"

bench: $(STAMP)
	$(PY) -m pyid.bench

# Bias study of every identification method (issue 15): 50 seeds x sigma 0.02, 0.2 K; minutes
study: $(STAMP) fmus/CSTR.fmu
	$(PY) -m pyid study $(S)

clean:
	rm -rf results build

# Monte Carlo sweep on Dask: make sweep S=scenarios/robustness.yaml
sweep: $(STAMP)
	$(PY) -m pyid sweep $(if $(filter command line,$(origin S)),$(S),scenarios/robustness.yaml)
