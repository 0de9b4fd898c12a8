# Two commands for users: `make run` (the paper's default experiment) and `make test`.
# Both create .venv if missing and install the project (and, as root on Debian, the ODE
# library sim=ode needs); both are idempotent.
# `make cluster-test` runs the tests on real cluster engines (root, Debian: it installs
# slurm-wlm and munge, starts a SLURM queue on localhost and stops it afterwards; the tests
# start their own Ray nodes). docs/cluster.md describes them.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
# torch is pinned and installed first: an unpinned torch could pull a multi-GB CUDA build.
TORCH := torch==2.13.0
ARGS ?=
# make test spreads the test files over one pytest-xdist worker per core (a file's tests stay
# on one worker, so its module fixtures are built once), at most 8 (each worker holds the
# engines in memory, and the tests start processes of their own); TEST_JOBS=0 runs them in
# this process.
TEST_JOBS ?= $(shell n=$$(nproc 2>/dev/null || echo 1); [ "$$n" -gt 8 ] && n=8; echo $$n)

.PHONY: run test test-fast cluster-test docs bench clean libode

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip

$(VENV)/.torch: | $(PY)
	$(PY) -m pip install -q $(TORCH)
	touch $@

# sim=ode loads the system's ODE (libode, not a Python package): installed with apt-get when
# it is missing, as root on Debian or Ubuntu; elsewhere nothing happens here and sim=ode says
# in one line what to install (plugins/ode/install-libode.sh). Order-only: it is checked on
# every run and never forces a reinstall of the venv.
libode:
	@plugins/ode/install-libode.sh

# setuptools tells every editable install of a package laid out as this one (its packages in
# folders of other names: plugins/, conf/) that "folders in your working directory with the same
# name as your package may take precedence" (an InformationOnly warning, which pip shows even
# with -q); there are none such here, so the build runs with that one message filtered out.
QUIET_BUILD := PYTHONWARNINGS="ignore:Editable installation"

$(VENV)/.installed: pyproject.toml $(VENV)/.torch | libode
	$(QUIET_BUILD) $(PY) -m pip install -q -e '.[all,test]' $(TORCH)
	touch $@

run: $(VENV)/.installed
	$(PY) -m morphdev $(ARGS)

test: $(VENV)/.installed
	$(PY) -m pytest -q -n $(TEST_JOBS) --dist loadfile --durations=15 $(ARGS)

# The development subset: every test not marked slow (no subprocess, no real run), under a minute.
test-fast: $(VENV)/.installed
	$(PY) -m pytest -q -m "not slow" $(ARGS)

cluster-test: $(VENV)/.installed
	tests/cluster/run.sh $(PY) $(ARGS)

clean:
	rm -rf build dist *.egg-info outputs multirun .pytest_cache
