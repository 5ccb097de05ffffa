# Two commands on a fresh clone: `make run` and `make test`. Both create .venv when missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
RUN_STAMP := $(VENV)/.installed-run
TEST_STAMP := $(VENV)/.installed-test

.PHONY: run test bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

# `make run` installs what the study needs; `make test` adds the test extra. (The distribution
# used to be called `proactive`: an older copy of it in .venv would import beside this one.)
$(RUN_STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip uninstall -q -y proactive 2>/dev/null || true
	$(BIN)/python -m pip install -q -e .
	touch $(RUN_STAMP)

$(TEST_STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip uninstall -q -y proactive 2>/dev/null || true
	$(BIN)/python -m pip install -q -e '.[test]'
	touch $(TEST_STAMP) $(RUN_STAMP)

# The main job: the paper's 240-trial study in simulation (results and report in out/paper-<digest>/;
# run it again and it resumes, or just prints the report).
run: $(RUN_STAMP)
	$(BIN)/proactive study specs/studies/paper.yaml --resume

# `-r s`: a skipped test says why at the end (a robot test skips when its loopback ports are taken).
test: $(TEST_STAMP)
	$(BIN)/python -m pytest -n 2 --dist loadgroup -r s $(PYTEST_ARGS)

bench: $(RUN_STAMP)
	$(BIN)/proactive bench

clean:
	rm -rf $(VENV) build *.egg-info
