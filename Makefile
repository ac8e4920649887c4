# The two set-up commands of the README. Each creates .venv (if missing), installs, and runs.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
MUJOCO_GL ?= egl
export MUJOCO_GL
DEMO := outputs/demo

.PHONY: demo test

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

# Main job: each task's best recipe on the three robot-only tasks, the human stretch and the human fold
# beside the scripted expert and random motion, held-out seeds 2000-2004 (benchmarks/configs/demo.yml), after recording the
# recipe's demonstrations and building its dictionaries into outputs/cache (which servo_for shares)
# -> outputs/demo/ (summary.md with intervals, plots, episode strips, rows.jsonl).
demo: $(BIN)/python
	$(BIN)/pip install -e ".[sweep]"
	$(BIN)/python -m benchmarks.sweep benchmarks/configs/demo.yml --out $(DEMO) --cache outputs/cache

test: $(BIN)/python
	$(BIN)/pip install -e ".[test]"
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -q -n auto --dist loadfile
