# The two commands of the README: `make demo` (the main job) and `make test` (the suite).
# Each creates the virtual environment on first use and installs what it needs.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip install --disable-pip-version-check -q -c constraints.txt

.PHONY: demo test bench clean

$(VENV)/.core: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PIP) -e .
	touch $@

$(VENV)/.dev: $(VENV)/.core
	$(PIP) -e ".[dev]"
	touch $@

demo: $(VENV)/.core
	$(PY) -m baselines.evaluate --out results

test: $(VENV)/.dev
	$(PY) -m ruff check .
	$(PY) -m ruff format --check .
	$(PY) -m pytest

bench: $(VENV)/.core
	for script in control_step world_step mission env_step; do \
		OPENBLAS_NUM_THREADS=1 $(PY) benchmarks/$$script.py || exit 1; done

clean:
	rm -rf $(VENV)
