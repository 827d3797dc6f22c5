# rlstudy — run `make` for the list of targets.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
RAY_STAMP := $(VENV)/.installed-ray
PROFILE ?= full
JOBS ?= 2
ONLY ?=
FORCE ?=
EXECUTOR ?= local
REV ?=
EPISODES ?= 150
RAY_ADDRESS ?=
# extra arguments for jupyter lab (e.g. LAB_ARGS='--port=8899 --no-browser'); as root it
# gets --allow-root (Jupyter refuses root otherwise)
LAB_ARGS ?=
ALLOW_ROOT = $(if $(filter 0,$(shell id -u)),--allow-root)

.DEFAULT_GOAL := help
.PHONY: help setup setup-ray lint test test-quick runs stale report verify timings lab bench clean

help: ## show this list of targets
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk 'BEGIN {FS = ":.*## "}; {printf "  make %-10s %s\n", $$1, $$2}'

$(STAMP): environment.txt pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q -r environment.txt
	$(PY) -m pip install -q --no-deps --no-build-isolation -e .
	$(PY) -m ipykernel install --sys-prefix --name python3 > /dev/null
	touch $(STAMP)

setup: $(STAMP) ## create .venv and install environment.txt and the package (only when they changed); strip notebook outputs before git sees them
	@if git rev-parse --git-dir > /dev/null 2>&1; then \
	  git config filter.nbclean.clean '$(VENV)/bin/python lib/rlstudy/nbclean.py'; \
	  git config filter.nbclean.smudge cat; fi

$(RAY_STAMP): $(STAMP) environment-ray.txt
	$(PY) -m pip install -q -r environment-ray.txt -c environment.txt
	touch $(RAY_STAMP)

setup-ray: $(RAY_STAMP) ## add Ray (environment-ray.txt) to .venv, for make runs EXECUTOR=ray (driver and workers)

lint: setup ## ruff and mypy
	$(PY) -m ruff check lib tests tools
	$(PY) -m mypy

test: setup ## run the test suite
	$(PY) -m pytest -q

test-quick: setup ## the test suite without the slow tests (those that train or execute notebooks)
	$(PY) -m pytest -q -m "not slow"

runs: setup ## run every params file through its notebook (PROFILE=full|smoke JOBS=2 ONLY=glob FORCE=1 EXECUTOR=local|ray RAY_ADDRESS=host:port)
	$(PY) -m rlstudy sweep --profile $(PROFILE) --jobs $(JOBS) $(if $(ONLY),--only '$(ONLY)') $(if $(FORCE),--force) --executor $(EXECUTOR) $(if $(RAY_ADDRESS),--address $(RAY_ADDRESS))

stale: setup ## list what make runs would train, without training (a dry run; PROFILE, ONLY, FORCE as for runs)
	$(PY) -m rlstudy sweep --profile $(PROFILE) --dry-run $(if $(ONLY),--only '$(ONLY)') $(if $(FORCE),--force)

report: setup ## run what is stale, then build the report as HTML and PDF (PROFILE=full|smoke)
	@status=0; $(MAKE) --no-print-directory runs || status=$$?; \
	$(PY) -m rlstudy report --profile $(PROFILE) || exit $$?; \
	if [ $$status -ne 0 ]; then echo "report built, but some runs failed (listed above)"; fi; \
	exit $$status

verify: setup ## retrain every committed run's seeds (EPISODES=150|all, ONLY=glob, PROFILE) and say which give their returns bit for bit here; writes nothing
	$(PY) -m rlstudy verify --profile $(PROFILE) --episodes $(EPISODES) $(if $(ONLY),--only '$(ONLY)')

timings: setup ## time the runs each wall-time claim compares, alone and alternating (reports/timings/isolated.csv; ~26 min, on a quiet machine)
	$(PY) tools/time_isolated.py

lab: setup ## start JupyterLab on 127.0.0.1 with the project's kernel and Jupyter's token (LAB_ARGS=...)
	@echo "Open notebooks/explore.ipynb first: every committed run as one frame (curves, ours vs the replica"
	@echo "vs published, comparisons, seeds that never learn). notebooks/dqn.ipynb and reinforce.ipynb train"
	@echo "one params file on quick defaults into reports/scratch/ (git-ignored; outputs never reach a commit)."
	$(VENV)/bin/jupyter lab --ip=127.0.0.1 --notebook-dir=. $(ALLOW_ROOT) $(LAB_ARGS)

bench: setup ## print seed-steps/s for stacked DQN (1, 5, 10 seeds) and REINFORCE (5 seeds), and the DQN gradient step by stack size; REV=<git revision> times this tree against it side by side
	$(PY) -m rlstudy bench $(if $(REV),--rev $(REV))

clean: ## remove the venv and caches (never the committed reports)
	rm -rf $(VENV) .pytest_cache lib/*.egg-info
	find . -name __pycache__ -prune -exec rm -rf {} +
