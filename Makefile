# The README's promises: `make run` and `make test` work on a fresh machine.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: run test lint bench reproduce clean java-test typecheck

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	# compile the kernels of the README's default run now, so a first `make run` finds them cached (issue 17)
	warm=$$(mktemp -d) && $(VENV)/bin/wisardq run --world env1 --preset paper-sim --out $$warm/run --quiet && rm -r $$warm
	touch $(STAMP)

## run: the main job - the paper's simulation experiment on the built-in default world
run: $(STAMP)
	$(VENV)/bin/wisardq run --world env1 --preset paper-sim --out runs/env1 --overwrite

## test: lint, type check and the whole test suite (the Java controller's JUnit tests included)
test: lint
	# the JUnit tests and mypy each keep one core busy, so they run side by side (issue 24, item 6)
	$(MAKE) --no-print-directory -j2 --output-sync=target java-test typecheck
	$(VENV)/bin/pytest -q -n auto --dist worksteal --durations=15

## lint: ruff over the sources, the tests, the benchmarks and the conformance generators
lint: $(STAMP)
	$(VENV)/bin/ruff check src tests benchmarks conformance

## typecheck: mypy, with pyproject.toml's settings
typecheck: $(STAMP)
	$(VENV)/bin/mypy

## java-test: the leJOS controller's JUnit tests (brick/lejos; Maven fetches its dependencies);
## with the venv in place they include the closed loop against `wisardq serve` / `wisardq run`
java-test:
	mvn -q -f brick/lejos verify $(if $(wildcard $(VENV)/bin/wisardq),-Dwisardq.bin=$(CURDIR)/$(VENV)/bin/wisardq)

bench: $(STAMP)
	$(VENV)/bin/wisardq bench

reproduce: $(STAMP)
	$(VENV)/bin/wisardq reproduce --out runs/reproduce --overwrite

clean:
	rm -rf $(VENV) runs .pytest_cache .mypy_cache .ruff_cache
