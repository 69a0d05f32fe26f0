# Two set-up commands on a fresh machine: `make demo` and `make test`.
# Both bootstrap .venv with everything (core, the sim and ray extras, the test tools) at the
# exact versions in constraints.txt. `make test-fast` leaves out the tests marked slow.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: venv demo test test-fast bench clean

venv: $(STAMP)

$(STAMP): pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -c constraints.txt -e '.[sim,ray,test]'
	touch $(STAMP)

demo: venv
	$(BIN)/grasplab reproduce goins --quick --resume --out out/demo

test: venv
	$(BIN)/python -m pytest -q -n 2

test-fast: venv
	$(BIN)/python -m pytest -q -n 2 -m "not slow"

bench: venv
	$(BIN)/python benchmarks/run_all.py

clean:
	rm -rf $(VENV) out .pytest_cache
