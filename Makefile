# rvelab: set up a virtual environment with the LAMMPS wheel, build the plugin, run.
#   make demo   - set up, then run the default scene (results/default.h5 and results/default.png)
#   make test   - set up, then run the test suite (what CI runs)
PYTHON ?= python3
VENV ?= .venv
BIN = $(VENV)/bin
LAMMPS_PIN = lammps[mpi]==2025.7.22.4.0
SOURCES = pyproject.toml $(wildcard plugins/*) $(wildcard lammps_fixes/*) \
          $(shell find src/rvelab -name '*.py' -o -name '*.toml')

.PHONY: setup demo test test-slow clean

setup: $(VENV)/.installed

$(VENV)/.installed: $(SOURCES)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	# build requirements in the venv, so the plugin compiles against the same wheel it runs with
	$(BIN)/python -m pip install --quiet "scikit-build-core>=0.10,<2" "$(LAMMPS_PIN)"
	$(BIN)/python -m pip install --quiet --no-build-isolation ".[test]"
	touch $@

demo: setup
	$(BIN)/rvelab demo --out results/default.h5

# one pytest worker per core (pytest-xdist), a test file's tests on one worker so its module fixtures are
# built once; the slowest tests listed at the end
test: setup
	$(BIN)/python -m pytest -q -n auto --dist loadfile --durations=15

test-slow: setup
	$(BIN)/python -m pytest -q -m slow

clean:
	rm -rf build results .pytest_cache
