# evakit: `make demo` runs the whole EVA study flow, `make test` runs lint and the test suite.
# Each sets itself up first on a fresh machine (scripts/setup.sh).

VENV := .venv
BIN := $(VENV)/bin

.PHONY: setup demo test lint bench clean

$(VENV)/.evakit-ready: pyproject.toml uv.lock scripts/setup.sh package-lock.json
	@bash scripts/setup.sh

setup: $(VENV)/.evakit-ready

demo: setup
	$(BIN)/evakit demo

lint: setup
	$(BIN)/ruff check evakit tests benchmarks

test: setup lint
	$(BIN)/python -m pytest
	$(BIN)/python -m pytest --doctest-modules evakit/stats

bench: setup
	$(BIN)/python benchmarks/run_all.py

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache
