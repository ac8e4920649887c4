# The two set-up commands of the README. Each creates .venv (if missing), installs, and runs.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
MUJOCO_GL ?= egl
export MUJOCO_GL

.PHONY: demo test

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

# Main job: roll out every registered task with its scripted expert; strips and metrics in outputs/demo.
demo: $(BIN)/python
	$(BIN)/pip install -e ".[rl,data]"
	$(BIN)/python -m scripts.rollout --policy expert --seeds 0-2 --out outputs/demo

test: $(BIN)/python
	$(BIN)/pip install -e ".[test]"
	$(BIN)/python -m pytest -q
