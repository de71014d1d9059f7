# The ways in: `make report` (the lab's sessions), `make demo` (the thesis's, simulated) and `make test` (see README).
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
CORES  ?= 2

LAB_SETTINGS := $(VENV)/share/jupyter/lab/settings

.PHONY: report demo test test-all lint exercises report-zip clean-results

$(STAMP): requirements.lock pyproject.toml notebooks/exercises/jupyterlab-overrides.json
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip==26.3
	$(BIN)/pip install --quiet -r requirements.lock
	$(BIN)/pip install --quiet --no-deps -e .
	$(BIN)/python -m ipykernel install --sys-prefix --name python3 >/dev/null
	# this venv's JupyterLab opens .py files as notebooks (jupytext); a user's own settings still win
	mkdir -p $(LAB_SETTINGS) && cp notebooks/exercises/jupyterlab-overrides.json $(LAB_SETTINGS)/overrides.json
	touch $(STAMP)

# The sessions of data/raw/ (config/config.yaml). Prints where the report is even when a session
# failed (the others go on: --keep-going). A run killed before (power cut, SIGKILL) left Snakemake's
# lock behind: it is cleared first, but only when no run of this folder is alive (spotcal.runlock);
# the killed jobs are redone (rerun-incomplete, profiles/default).
RESULTS := results
LOGS    := logs
CONFIG  :=
report: $(STAMP)
	@$(BIN)/python -m spotcal.runlock sh -c '$(BIN)/snakemake $(CONFIG) --unlock >/dev/null 2>&1'
	@$(BIN)/snakemake --cores $(CORES) --keep-going $(CONFIG); status=$$?; \
	  if [ -f $(RESULTS)/index.html ]; then echo "Report: $(CURDIR)/$(RESULTS)/index.html"; \
	  else for r in $(RESULTS)/*/report.html; do [ -f "$$r" ] && echo "Report: $(CURDIR)/$$r"; done; fi; \
	  if [ $$status -ne 0 ]; then echo "Some jobs failed: see the 'Error in rule' lines above and $(LOGS)/"; fi; \
	  exit $$status

# The thesis's experiments on the digital twin and the simulated planning study (config/demo.yaml),
# in demo/ (raw, results, logs), apart from the lab's own sessions.
demo:
	@$(MAKE) --no-print-directory report CONFIG="--configfile config/demo.yaml" RESULTS=demo/results LOGS=demo/logs

# On $(CORES) workers (pytest-xdist; a test file stays on one worker, so do its fixtures). The slow
# set (pytest -m slow: statistical studies, real data, whole pipelines over many sessions) runs in
# CI (CI=true) and in test-all.
PYTEST := $(BIN)/python -m pytest -n $(CORES) --dist loadfile

test: lint
	$(PYTEST) $(if $(CI),,-m "not slow")

test-all: lint
	$(PYTEST)

# ruff (pinned in requirements.lock, configured in pyproject.toml) and Snakemake's own linter
lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/snakemake --lint

# The lab exercises in JupyterLab: a double click on a .py exercise opens it as a notebook.
exercises: $(STAMP)
	$(BIN)/jupyter lab $(if $(filter 0,$(shell id -u)),--allow-root) notebooks/exercises

# Snakemake's own self-contained report (categories and captions: workflow/report/), after `make report`.
report-zip: report
	$(BIN)/snakemake --report results/report.zip
	@echo "Snakemake report: $(CURDIR)/results/report.zip"

clean-results:
	rm -rf results logs demo/results demo/logs benchmarks/out
