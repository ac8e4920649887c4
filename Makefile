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

# Main job: the quick profile of the resumable sweep (benchmarks/configs/quick.yml): ClothFold-v0
# and ClothPlace-v0 x {scripted expert, random, do nothing, HOW+HOG dictionary servo} x {default
# cloth, towel} x held-out seeds 2000-2004, the servo's dictionaries built from expert
# demonstrations first -> outputs/demo/ (summary.md with intervals, plots, episode strips, rows.jsonl).
demo: $(BIN)/python
	$(BIN)/pip install -e ".[sweep]"
	$(BIN)/python -m benchmarks.sweep --quick --out $(DEMO)

test: $(BIN)/python
	$(BIN)/pip install -e ".[test]"
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -q -n auto --dist loadfile
