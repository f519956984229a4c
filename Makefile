# texsketch — set-up, demo and tests on a fresh machine with Python 3.11.
#   make demo   create .venv, install, colorize the bundled samples into out/demo/
#   make test   create/update .venv, install everything the tests need, run the whole suite
#   make test-fast  the suite without the tests marked slow
#   make blender  create .venv-blender (bpy 5.0.1 + numpy<2) for the Blender renderer
PYTHON ?= python3.11
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
OUT    ?= out/demo
PYTEST_ARGS ?=

.PHONY: demo test test-fast venv install browser blender lint bench figures clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# Reinstall whenever the project's metadata changes.
$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[all]"
	touch $@

venv install: $(STAMP)

demo: $(STAMP)
	$(BIN)/texsketch demo -o $(OUT)

# The page tests drive Debian's chromium through Playwright (no browser download).
browser:
	@command -v chromium >/dev/null 2>&1 || { \
	  echo "installing Debian chromium for the browser tests"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; }

# The Blender renderer's own environment (bpy needs numpy < 2; nothing else of ours).
BLENDER_VENV ?= .venv-blender
BLENDER_STAMP := $(BLENDER_VENV)/.installed
$(BLENDER_STAMP):
	$(PYTHON) -m venv $(BLENDER_VENV)
	$(BLENDER_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(BLENDER_VENV)/bin/python -m pip install --quiet "bpy==5.0.1" "numpy<2"
	touch $@

blender: $(BLENDER_STAMP)

# Paths (tests, texsketch, study, README.md) and --doctest-modules come from pyproject.
test: $(STAMP) browser $(BLENDER_STAMP)
	TEXSKETCH_REQUIRE_BROWSER=1 TEXSKETCH_REQUIRE_BLENDER=1 $(BIN)/python -m pytest $(PYTEST_ARGS)
	@if ls notebooks/*.ipynb >/dev/null 2>&1; then \
	  $(BIN)/python -m pytest --nbval-lax -p no:cacheprovider notebooks; fi

# The suite without the tests marked slow (study simulations, browser, subprocess and
# end-to-end runs): the edit-test loop. Paths, doctests and README come from pyproject.
test-fast: $(STAMP)
	$(BIN)/python -m pytest -m "not slow" $(PYTEST_ARGS)

lint: $(STAMP)
	$(BIN)/ruff check texsketch study tests benchmarks
	$(BIN)/mypy

bench: $(STAMP)
	$(BIN)/texsketch bench

figures: $(STAMP)
	$(BIN)/python figures/make_figures.py

clean:
	rm -rf $(VENV) $(BLENDER_VENV) out .pytest_cache
