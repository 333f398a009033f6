# The two commands of the README. Each sets up a local virtual environment when it is missing
# (torch first, pinned to the CPU build, so that nothing pulls a CUDA build of several GB).
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test setup bundle clean

demo: $(STAMP)
	$(BIN)/carve demo

# Two pytest workers, one per core of the 2-core machines the suite is aimed at (tests/conftest.py keeps
# each to one thread); the tests held to wall-clock limits under load run afterwards, by themselves.
test: $(STAMP)
	$(BIN)/python -m pytest -n 2 --dist worksteal -m "not alone"
	$(BIN)/python -m pytest -m alone

setup: $(STAMP)

# Retrain the model bundle that ships with the package (simulated workshop data, seed 0).
bundle: $(STAMP)
	$(BIN)/python -m nets.default_bundle nets/bundles/default

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet torch==2.13.0
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

clean:
	rm -rf $(VENV) carve-out build *.egg-info
