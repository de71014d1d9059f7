# The two ways in: `make report` and `make test` (see README).
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
CORES  ?= 2

.PHONY: report test lint report-zip clean-results

$(STAMP): requirements.lock pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip==26.3
	$(BIN)/pip install --quiet -r requirements.lock
	$(BIN)/pip install --quiet --no-deps -e .
	$(BIN)/python -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $(STAMP)

# Prints where the report is even when a session failed (the others go on: --keep-going). A run
# killed before (power cut, SIGKILL) left Snakemake's lock behind: it is cleared first, but only
# when no run of this folder is alive (spotcal.runlock); the killed jobs are redone
# (rerun-incomplete, profiles/default).
report: $(STAMP)
	@$(BIN)/python -m spotcal.runlock sh -c '$(BIN)/snakemake --unlock >/dev/null 2>&1'
	@$(BIN)/snakemake --cores $(CORES) --keep-going; status=$$?; \
	  if [ -f results/index.html ]; then echo "Report: $(CURDIR)/results/index.html"; \
	  else for r in results/*/report.html; do [ -f "$$r" ] && echo "Report: $(CURDIR)/$$r"; done; fi; \
	  if [ $$status -ne 0 ]; then echo "Some jobs failed: see the 'Error in rule' lines above and logs/"; fi; \
	  exit $$status

test: lint
	$(BIN)/python -m pytest

# ruff (pinned in requirements.lock, configured in pyproject.toml) and Snakemake's own linter
lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/snakemake --lint

# Snakemake's own self-contained report (categories and captions: workflow/report/), after `make report`.
report-zip: report
	$(BIN)/snakemake --report results/report.zip
	@echo "Snakemake report: $(CURDIR)/results/report.zip"

clean-results:
	rm -rf results logs benchmarks/out
