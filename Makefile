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

# Main job (about 2 minutes): every task rolled out by its scripted expert (strips + metrics), then
# the HOW servo pipeline on ClothFold-v0: expert demonstrations of seeds 0-9 -> a how+hog
# dictionary -> closed loop on held-out seeds 2000-2004 against the random policy.
demo: $(BIN)/python
	$(BIN)/pip install -e ".[rl,data]"
	$(BIN)/python -m scripts.rollout --policy expert --seeds 0-2 --out $(DEMO)/experts
	$(BIN)/python -m scripts.collect_demos --env ClothFold-v0 --source expert --seeds 0-9 \
		--out $(DEMO)/datasets --overwrite
	$(BIN)/python -m scripts.build_dictionary --dataset cloth/fold-expert-s0-9-v0 \
		--datasets-root $(DEMO)/datasets --feature how+hog --n-pairs 3000 --n-words 200 \
		--out $(DEMO)/fold-how+hog.npz
	$(BIN)/python -m scripts.evaluate_servo --env ClothFold-v0 --method how --dictionary $(DEMO)/fold-how+hog.npz \
		--gain 2 --seeds 2000-2004 --out $(DEMO)/eval/fold-how
	$(BIN)/python -m scripts.evaluate_servo --env ClothFold-v0 --method random --seeds 2000-2004 \
		--out $(DEMO)/eval/fold-random

test: $(BIN)/python
	$(BIN)/pip install -e ".[test]"
	$(BIN)/python -m pytest -q
