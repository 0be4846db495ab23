# The two commands of the README: `make demo` (the main job) and `make test` (the suite).
# Each creates the virtual environment on first use and installs what it needs.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip install --disable-pip-version-check -q -c constraints.txt

.PHONY: demo test rllib test-rllib bench rl-results clean

$(VENV)/.core: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PIP) -e .
	touch $@

$(VENV)/.dev: $(VENV)/.core
	$(PIP) -e ".[dev]"
	touch $@

# `make demo VIDEO=demo.gif` also writes an animation of every run (`--video`, one file per run).
demo: $(VENV)/.core
	$(PY) -m baselines.evaluate --out results $(if $(VIDEO),--video $(VIDEO))

# The compiled kernels' tests run a second time with numba's bounds checks (their own cache):
# an index out of an array's bounds raises there instead of writing past it.
KERNEL_TESTS := tests/world tests/test_controller.py tests/test_hqp_known.py \
	tests/test_hqp_properties.py tests/test_hqp_descent.py tests/envs/test_env_fuzz.py \
	tests/envs/test_env_observation.py tests/test_kinematics.py tests/test_control_table.py

# The oldest pymunk of the supported range (pyproject.toml), which has none of the internals
# of the compiled physics path: the world runs on its public-API path there.
OLDEST_PYMUNK := 7.0.1
PHYSICS_TESTS := tests/world tests/test_simulation.py tests/test_mission.py \
	tests/envs/test_env_api.py tests/envs/test_env_determinism.py

$(VENV)/pymunk-$(OLDEST_PYMUNK): $(VENV)/.core
	$(PY) -m pip install --disable-pip-version-check -q --no-deps --target $@ pymunk==$(OLDEST_PYMUNK)

test: $(VENV)/.dev $(VENV)/pymunk-$(OLDEST_PYMUNK)
	$(PY) -m ruff check .
	$(PY) -m ruff format --check .
	$(PY) -m pytest
	NUMBA_BOUNDSCHECK=1 NUMBA_CACHE_DIR=$(VENV)/numba-boundscheck $(PY) -m pytest -q $(KERNEL_TESTS)
	PYTHONPATH=$(VENV)/pymunk-$(OLDEST_PYMUNK) $(PY) -m pytest -q -rs $(PHYSICS_TESTS)

# Ray RLlib in its own venv: ray pins its own gymnasium (1.2.2 for ray 2.60), the main venv
# has the newest. `make rllib` builds it (the rllib extra, pytest, and hypothesis for
# tests/conftest.py); `make test-rllib` runs the RLlib tests there (tests/rllib, skipped by
# `make test`) and the env API tests again, under ray's gymnasium.
RLLIB_VENV ?= .venv-rllib
RLLIB_PY := $(RLLIB_VENV)/bin/python
RLLIB_PIP := $(RLLIB_PY) -m pip install --disable-pip-version-check -q -c constraints.txt
RLLIB_TESTS := tests/rllib tests/envs/test_env_api.py tests/envs/test_parallel_env.py \
	tests/envs/test_env_registry.py

$(RLLIB_VENV)/.rllib: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(RLLIB_VENV)
	$(RLLIB_PIP) -e ".[rllib]" "pytest>=8" "hypothesis>=6.100"
	touch $@

rllib: $(RLLIB_VENV)/.rllib

test-rllib: $(RLLIB_VENV)/.rllib
	OPENBLAS_NUM_THREADS=1 $(RLLIB_PY) -m pytest -q $(RLLIB_TESTS)

bench: $(VENV)/.core
	for script in control_step world_step mission env_step construction; do \
		OPENBLAS_NUM_THREADS=1 $(PY) benchmarks/$$script.py || exit 1; done

# The RL study behind the README's tables: trains every seed not yet in results/rl/ (two
# runs side by side; the RLlib ones in the RLlib venv), evaluates every policy, the HQP and the
# oracle on 50 test episodes, and writes the rliable aggregates and the learning curves
# (docs/rl/).
rl-results: $(VENV)/.dev $(RLLIB_VENV)/.rllib
	OPENBLAS_NUM_THREADS=1 $(PY) -m agents.study all --jobs 2 --episodes 50

clean:
	rm -rf $(VENV) $(RLLIB_VENV)
