# make demo: create the environment, install, and run the paper's experiments into out/
# make test: create the environment if needed and run the tests
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test test-all bench clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test,dask,browser,mavlink,zones,rl,jsbsim,orca]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/uavdaa reproduce all --out out/

# the tests of one file share a worker (--dist loadfile): module fixtures such as the DAIDALUS build run once
test: $(STAMP)
	$(BIN)/python -m pytest -q -m "not slow" -n auto --dist loadfile

test-all: $(STAMP)
	$(BIN)/python -m pytest -q -n auto --dist loadfile

bench: $(STAMP)
	$(BIN)/uavdaa bench

clean:
	rm -rf $(VENV) out build src/*.egg-info
