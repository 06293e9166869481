"""The layering of DESIGN.md: the same code must run on a real robot.

Parses every module's imports (no import side effects) and checks that layers 0-1, the
skills and the agent never import the simulator, a backend or MuJoCo.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "curiousbot"
ROBOT_AGNOSTIC = ["graph", "mapping", "perception", "slam", "planning", "skills", "agent.py"]
FORBIDDEN = ("curiousbot.sim", "curiousbot.robots.sim", "curiousbot.robots.spot", "mujoco")


def imported_modules(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def modules_of(part: str) -> list[Path]:
    target = PACKAGE / part
    if target.is_file():
        return [target]
    return sorted(target.rglob("*.py")) if target.exists() else []


@pytest.mark.parametrize("part", ROBOT_AGNOSTIC)
def test_robot_agnostic_code_never_imports_the_simulator(part: str) -> None:
    offending = [
        f"{path.relative_to(PACKAGE)} imports {name}"
        for path in modules_of(part)
        for name in imported_modules(path)
        if name.startswith(FORBIDDEN)
    ]
    assert not offending, offending


def test_the_check_sees_imports() -> None:
    assert "curiousbot.sim.world" in imported_modules(PACKAGE / "eval" / "survey.py")
    assert modules_of("graph"), "the graph package must exist"
