# The two entry points of the README. Each does the whole set-up itself (apt packages,
# .venv, pip) through scripts/setup.sh, which is idempotent.
SHELL := /bin/bash
VENV := .venv
# MUJOCO_GL is left to curiousbot.sim.gl, which probes EGL then OSMesa (set it to force one).

.PHONY: setup demo test lint

setup:
	bash scripts/setup.sh

demo: setup
	$(VENV)/bin/curiousbot explore household --goal "collect toy" --seed 0 --out runs/demo

lint: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/mypy curiousbot

test: lint
	$(VENV)/bin/python -m pytest
