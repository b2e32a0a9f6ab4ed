PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
# one test process more than cores: many tests wait on a subprocess (the CLI, OMPL's workers, a browser)
TEST_JOBS ?= $(shell echo $$(( $$(nproc 2>/dev/null || echo 2) + 1 )))

.PHONY: demo test install install-test browser clean bench bench-defaults serve warmup docs

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

install: $(BIN)/python
	$(BIN)/pip install -q -e .

install-test: $(BIN)/python
	$(BIN)/pip install -q --no-compile -e ".[test,cluster,web,browser-test]"
	@# bytecode, also where PYTHONDONTWRITEBYTECODE is set (every test process imports these), on
	@# every core, without the dependencies' test suites and what no test imports (pip's serial compile: 40 s)
	$(BIN)/python -m compileall -q -j 0 -x '/(tests?|pip|setuptools|Cython|pygments|plotly/(validators|graph_objs))/' $$($(BIN)/python -c "import sysconfig; print(sysconfig.get_path('purelib'))") >/dev/null || true
	$(BIN)/python -m compileall -q planarmp tests >/dev/null

# Debian's Chromium for the browser tests (root on a fresh machine installs it); without it
# those tests report as skipped, with the reason
browser:
	@command -v chromium >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing Debian's chromium for the browser tests"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null) \
	      || echo "could not install chromium: the browser tests will be skipped"; \
	  else echo "chromium is missing and cannot be installed here: the browser tests will be skipped"; fi; }

demo: install
	MPLBACKEND=Agg $(BIN)/python examples/demo_all.py

test: install-test browser
	$(BIN)/ruff check .
	MPLBACKEND=Agg $(BIN)/python -m pytest -n $(TEST_JOBS) --dist loadgroup

# the API reference from the docstrings: HTML in out/api, any Sphinx warning an error
docs: $(BIN)/python
	@$(BIN)/python -c "import planarmp" 2>/dev/null || $(BIN)/pip install -q -e .
	@$(BIN)/python -c "import sphinx" 2>/dev/null || $(BIN)/pip install -q "sphinx>=7"
	$(BIN)/sphinx-build -q -W -b html docs/api out/api

bench: install
	$(BIN)/python benchmarks/ompl_callbacks.py
	$(BIN)/python benchmarks/defaults.py
	$(BIN)/python benchmarks/compare.py
	$(BIN)/python benchmarks/grid.py
	$(BIN)/python benchmarks/jps.py
	$(BIN)/python benchmarks/needle.py
	$(BIN)/python benchmarks/car.py
	$(BIN)/python benchmarks/carlike.py
	$(BIN)/python benchmarks/arm.py
	$(BIN)/python benchmarks/movingai.py
	$(BIN)/python benchmarks/startup.py

serve: install
	$(BIN)/pip install -q -e ".[web]"
	$(BIN)/planarmp serve

clean:
	rm -rf $(VENV) out build *.egg-info
	find planarmp -name '*.nbi' -delete -o -name '*.nbc' -delete

warmup: install
	$(BIN)/planarmp warmup --all

bench-defaults: install
	$(BIN)/python benchmarks/defaults.py
