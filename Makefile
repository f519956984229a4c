# texsketch — set-up, demo and tests on a fresh machine with Python 3.11.
#   make demo        create .venv, install the core (locked), colorize the bundled samples
#   make test        create/update .venv, install everything (locked), run the whole suite
#   make test-fast   the suite without the tests marked slow
#   make test-latest the suite in .venv-latest on the newest releases pyproject allows
#   make lock        re-resolve requirements/*.txt (the hash-checked lock) from pyproject
#   make blender     create .venv-blender (bpy 5.0.1 + numpy<2, locked) for the Blender renderer
# Installs go through uv (bootstrapped from PyPI into the venv itself, pinned below); every
# requirement comes from requirements/*.txt with its hashes checked. The README gives the
# plain-pip commands for the same lock.
PYTHON ?= python3.11
VENV   ?= .venv
BIN    := $(VENV)/bin
UV_VERSION := 0.13.15
UV     := $(BIN)/uv
# uv's own index and cache settings come from the environment (UV_INDEX_URL, UV_CACHE_DIR)
UV_PIP  = $(UV) pip install --quiet --require-hashes
OUT    ?= out/demo
PYTEST_ARGS ?=
REQ    := requirements

.PHONY: demo test test-fast test-latest lock venv install browser blender lint bench figures clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet "uv==$(UV_VERSION)"

# The project itself: editable, no dependencies of its own (they come from the lock), built
# with the locked setuptools instead of whatever a build environment would fetch.
define install_project
	$(UV_PIP) --python $(1)/bin/python -r $(REQ)/build.txt
	$(UV) pip install --quiet --python $(1)/bin/python --no-deps --no-build-isolation -e .
endef

# make demo: the core only (numpy, scipy, scikit-image, OpenCV, Pillow)
$(VENV)/.installed-demo: pyproject.toml $(REQ)/demo.txt $(REQ)/build.txt | $(BIN)/python
	$(UV_PIP) --python $(BIN)/python -r $(REQ)/demo.txt
	$(call install_project,$(VENV))
	touch $@

# make test: every extra (JupyterLab, Dask, Playwright, statsmodels, onnxruntime, ...)
$(VENV)/.installed-test: pyproject.toml $(REQ)/test.txt $(REQ)/build.txt | $(BIN)/python
	$(UV_PIP) --python $(BIN)/python -r $(REQ)/test.txt
	$(call install_project,$(VENV))
	touch $@ $(VENV)/.installed-demo

STAMP := $(VENV)/.installed-test
venv install: $(STAMP)

demo: $(VENV)/.installed-demo
	$(BIN)/texsketch demo -o $(OUT)

# The page tests drive Debian's chromium through Playwright (no browser download).
browser:
	@command -v chromium >/dev/null 2>&1 || { \
	  echo "installing Debian chromium for the browser tests"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; }

# The Blender renderer's own environment (bpy needs numpy < 2; nothing else of ours).
BLENDER_VENV ?= .venv-blender
BLENDER_STAMP := $(BLENDER_VENV)/.installed
$(BLENDER_STAMP): $(REQ)/blender.txt | $(BIN)/python
	$(PYTHON) -m venv $(BLENDER_VENV)
	$(UV_PIP) --python $(BLENDER_VENV)/bin/python -r $(REQ)/blender.txt
	touch $@

blender: $(BLENDER_STAMP)

# Paths (tests, texsketch, study, README.md) and --doctest-modules come from pyproject.
define run_suite
	TEXSKETCH_REQUIRE_BROWSER=1 TEXSKETCH_REQUIRE_BLENDER=1 $(1)/bin/python -m pytest $(PYTEST_ARGS)
	@if ls notebooks/*.ipynb >/dev/null 2>&1; then \
	  $(1)/bin/python -m pytest --nbval-lax -p no:cacheprovider notebooks; fi
endef

test: $(STAMP) browser $(BLENDER_STAMP)
	$(call run_suite,$(VENV))

# The newest releases that pyproject allows, in a venv of their own (the lock untouched):
# finds the next upstream break with one command.
LATEST_VENV ?= .venv-latest
test-latest: browser $(BLENDER_STAMP) | $(BIN)/python
	rm -rf $(LATEST_VENV)
	$(PYTHON) -m venv $(LATEST_VENV)
	$(UV) pip install --quiet --python $(LATEST_VENV)/bin/python --refresh --resolution highest -e ".[all]"
	$(UV) pip freeze --python $(LATEST_VENV)/bin/python > $(LATEST_VENV)/versions.txt
	@echo "testing the newest releases: $(LATEST_VENV)/versions.txt"
	$(call run_suite,$(LATEST_VENV))

# Re-resolve the lock from pyproject, hashes included. uv keeps the versions already pinned
# where pyproject still allows them; `make lock UPGRADE=--upgrade` takes the newest instead.
UPGRADE ?=
COMPILE = $(UV) pip compile --quiet --universal --python-version 3.11 --generate-hashes $(UPGRADE)
lock: | $(BIN)/python
	$(COMPILE) pyproject.toml -o $(REQ)/demo.txt
	$(COMPILE) pyproject.toml --extra all -o $(REQ)/test.txt
	$(COMPILE) $(REQ)/build.in -o $(REQ)/build.txt
	$(COMPILE) $(REQ)/blender.in -o $(REQ)/blender.txt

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
	rm -rf $(VENV) $(BLENDER_VENV) $(LATEST_VENV) out .pytest_cache
