# The two commands a newcomer needs: `make run` and `make test` (see README.md).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PORT ?= 8080

.PHONY: install run test lint format bench clean

install: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip uninstall --quiet --yes workbench 2>/dev/null || true  # the old dist name
	$(BIN)/python -m pip install --quiet -e ".[test,peers]"
	# an editable install leaves the sources uncompiled; where PYTHONDONTWRITEBYTECODE is set
	# (this machine) every command would compile its ~75 modules again (0.1 s of start-up)
	$(BIN)/python -m compileall -q workbench assets
	touch $(STAMP)

run: install
	$(BIN)/workbench serve --host 127.0.0.1 --port $(PORT) --scene scenes/demo.json

lint: install
	$(BIN)/ruff check workbench tests scripts
	$(BIN)/ruff format --check workbench tests scripts

format: install
	$(BIN)/ruff format workbench tests scripts
	$(BIN)/ruff check --fix workbench tests scripts

test: install lint
	$(BIN)/python -m pytest -q -p no:cacheprovider

clean:
	rm -rf $(VENV) build *.egg-info
