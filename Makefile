# The two entry points of the README. Each does the whole set-up itself (apt packages,
# .venv, pip) through scripts/setup.sh, which is idempotent.
SHELL := /bin/bash
VENV := .venv
export MUJOCO_GL ?= egl
export PYOPENGL_PLATFORM ?= egl

.PHONY: setup demo test lint

setup:
	bash scripts/setup.sh

demo: setup
	$(VENV)/bin/curiousbot survey household --seed 0 --out runs/demo

lint: setup
	$(VENV)/bin/ruff check .

test: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/python -m pytest
