# Two commands do all the set-up: `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python

.PHONY: demo test docs codegen bench clean

$(VENV)/bin/python:
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip

$(VENV)/.installed: $(VENV)/bin/python pyproject.toml
	$(PY) -m pip install -q -e .
	touch $@

# The tests build the docs too (tests/test_docs.py: numpydoc validation, warnings as errors).
$(VENV)/.installed-test: $(VENV)/bin/python pyproject.toml
	$(PY) -m pip install -q -e '.[test,docs]'
	touch $@ $(VENV)/.installed

$(VENV)/.installed-docs: $(VENV)/bin/python pyproject.toml
	$(PY) -m pip install -q -e '.[docs]'
	touch $@ $(VENV)/.installed

demo: $(VENV)/.installed
	$(VENV)/bin/autovoyage demo --out out/demo

test: $(VENV)/.installed-test
	CI=1 MPLBACKEND=Agg $(PY) -m pytest  # CI=1: the derandomised hypothesis profile

# HTML API reference and the executed notebooks, offline; warnings are errors. -E: a fresh
# environment, so the notebooks run against the current code every time.
docs: $(VENV)/.installed-docs
	$(VENV)/bin/sphinx-build -W --keep-going -E -b html docs docs/_build/html

codegen: $(VENV)/.installed
	$(VENV)/bin/autovoyage codegen

bench: $(VENV)/.installed
	$(PY) benchmarks/bench_plant_rollout.py
	$(PY) benchmarks/bench_allocation.py

clean:
	rm -rf out .pytest_cache
