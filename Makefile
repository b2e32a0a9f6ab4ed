PY ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: demo test install install-test clean bench bench-defaults

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

install: $(BIN)/python
	$(BIN)/pip install -q -e .

install-test: $(BIN)/python
	$(BIN)/pip install -q -e ".[test,cluster]"

demo: install
	MPLBACKEND=Agg $(BIN)/python examples/demo_all.py

test: install-test
	$(BIN)/ruff check .
	MPLBACKEND=Agg $(BIN)/python -m pytest

bench: install
	$(BIN)/python benchmarks/ompl_callbacks.py
	$(BIN)/python benchmarks/defaults.py
	$(BIN)/python benchmarks/compare.py
	$(BIN)/python benchmarks/grid.py
	$(BIN)/python benchmarks/needle.py
	$(BIN)/python benchmarks/car.py
	$(BIN)/python benchmarks/arm.py

clean:
	rm -rf $(VENV) out build *.egg-info
	find planarmp -name '*.nbi' -delete -o -name '*.nbc' -delete

bench-defaults: install
	$(BIN)/python benchmarks/defaults.py
