"""The layering of docs/architecture.md: the same code must run on a real robot.

Reads the layer table of docs/architecture.md (the table after the `layers` marker), parses
every module's imports (no import side effects) and checks that each module falls in one
row, that no module imports from a higher layer, and that the rows marked sim-free never
import the simulator, a backend or MuJoCo. The checker is run on a throwaway package too,
to show that it catches an upward import.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "curiousbot"
ARCHITECTURE = REPO / "docs" / "architecture.md"
FORBIDDEN = ("curiousbot.sim", "curiousbot.robots.sim", "curiousbot.robots.spot", "mujoco")


def forbidden(name: str, own: str = "") -> bool:
    """Whether importing `name` breaks sim-freedom: the simulator, a backend or MuJoCo
    (whole package names only: `curiousbot.robots.spot_emulator` is not the Spot backend),
    except the importing module's own package `own` (the Spot backend imports itself)."""
    for prefix in FORBIDDEN:
        if name == prefix or name.startswith(prefix + "."):
            return not (own and (name == own or name.startswith(own + ".")))
    return False


def own_package(module: Path) -> str:
    """`curiousbot/robots/spot/robot.py` -> `curiousbot.robots.spot` (the backend it is in)."""
    parts = module.relative_to(REPO).with_suffix("").parts
    for depth in (3, 2):
        candidate = ".".join(parts[:depth])
        if candidate in FORBIDDEN:
            return candidate
    return ""


@dataclass(frozen=True)
class Row:
    layer: int
    paths: tuple[str, ...]  # relative to the repository: `curiousbot/graph`, `.../agent.py`
    sim_free: bool
    planned: bool


def parse_layers(markdown: str) -> list[Row]:
    """The rows of the first table after the `<!-- layers` marker."""
    lines = markdown.split("<!-- layers", 1)[1].splitlines()[1:]
    rows = []
    for line in lines:
        if not line.startswith("|"):
            break
        cells = [cell.strip() for cell in line.strip().strip("|").split("|")]
        if not cells[0].isdigit():
            continue  # the header and its rule
        rows.append(
            Row(
                layer=int(cells[0]),
                paths=tuple(re.findall(r"`([^`]+)`", cells[1])),
                sim_free=cells[3] == "yes",
                planned="(planned)" in cells[2],
            )
        )
    return rows


def row_of(relative: str, rows: list[Row]) -> Row | None:
    """The row of a module path (`curiousbot/sim/world.py`): the longest listed prefix."""
    best: tuple[int, Row] | None = None
    for row in rows:
        for path in row.paths:
            if (relative == path or relative.startswith(path.rstrip("/") + "/")) and (
                best is None or len(path) > best[0]
            ):
                best = (len(path), row)
    return None if best is None else best[1]


def imported_modules(path: Path, package_dir: Path = PACKAGE) -> set[str]:
    """Every module `path` imports (dotted), relative imports resolved, `from a import b`
    giving `a.b` as well (b may be a module)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    here = list(path.relative_to(package_dir.parent).with_suffix("").parts)
    if here[-1] == "__init__":
        here.pop()
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = here[: len(here) - node.level + (path.name == "__init__.py")]
                base = ".".join([*anchor, *([base] if base else [])])
            names.add(base)
            names.update(f"{base}.{alias.name}" for alias in node.names)
    return names


def module_file(name: str, package_dir: Path) -> Path | None:
    """The file of a dotted module inside the package, or None (outside, or not a module)."""
    parts = name.split(".")
    if parts[0] != package_dir.name:
        return None
    target = package_dir.joinpath(*parts[1:])
    for candidate in (target.with_suffix(".py"), target / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def layer_violations(package_dir: Path, rows: list[Row]) -> list[str]:
    """Modules without a row, imports from a higher layer, sim imports of sim-free rows."""
    root = package_dir.parent
    problems = []
    for path in sorted(package_dir.rglob("*.py")):
        where = path.relative_to(root).as_posix()
        row = row_of(where, rows)
        if row is None:
            problems.append(f"{where} is in no row of the layer table")
            continue
        for name in sorted(imported_modules(path, package_dir)):
            if row.sim_free and forbidden(
                name, own_package(path) if path.is_relative_to(REPO) else ""
            ):
                problems.append(f"{where} (sim-free) imports {name}")
            target = module_file(name, package_dir)
            if target is None:
                continue
            target_row = row_of(target.relative_to(root).as_posix(), rows)
            if target_row is not None and target_row.layer > row.layer:
                problems.append(
                    f"{where} (layer {row.layer}) imports {name} (layer {target_row.layer})"
                )
    return problems


ROWS = parse_layers(ARCHITECTURE.read_text(encoding="utf-8"))


def test_the_table_lists_every_layer_and_existing_paths() -> None:
    assert sorted({row.layer for row in ROWS}) == [0, 1, 2, 3, 4]
    for row in ROWS:
        for path in row.paths:
            assert (REPO / path).exists() or row.planned, f"{path} does not exist"


def test_every_module_has_a_layer_and_imports_nothing_above_it() -> None:
    problems = layer_violations(PACKAGE, ROWS)
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("path", sorted({p for row in ROWS if row.sim_free for p in row.paths}))
def test_sim_free_code_never_imports_the_simulator(path: str) -> None:
    target = REPO / path
    modules = [target] if target.is_file() else sorted(target.rglob("*.py"))
    assert modules, f"{path} has no module"
    offending = [
        f"{module.relative_to(REPO)} imports {name}"
        for module in modules
        for name in imported_modules(module)
        if forbidden(name, own_package(module))
    ]
    assert not offending, offending


def test_the_check_sees_imports() -> None:
    assert "curiousbot.sim.world" in imported_modules(PACKAGE / "eval" / "session.py")
    assert "curiousbot.categories" in imported_modules(PACKAGE / "planning" / "rule.py")
    assert row_of("curiousbot/robots/sim/robot.py", ROWS).layer == 2  # type: ignore[union-attr]
    assert row_of("curiousbot/robots/base.py", ROWS).layer == 0  # type: ignore[union-attr]
    assert row_of("curiousbot/skills/base.py", ROWS).sim_free  # type: ignore[union-attr]


TOY_TABLE = """
<!-- layers -->
| layer | modules | owns | sim-free |
|---|---|---|---|
| 0 | `toy/__init__.py`, `toy/low.py` | the bottom | yes |
| 1 | `toy/high` | the top | yes |
"""


def make_toy(tmp_path: Path, low_source: str) -> Path:
    package = tmp_path / "toy"
    (package / "high").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "high" / "__init__.py").write_text("from toy import low\n")
    (package / "high" / "part.py").write_text("X = 1\n")
    (package / "low.py").write_text(low_source)
    return package


def test_the_check_fails_on_an_upward_import(tmp_path: Path) -> None:
    rows = parse_layers(TOY_TABLE)
    assert layer_violations(make_toy(tmp_path / "a", "import math\n"), rows) == []
    upward = make_toy(tmp_path / "b", "def f():\n    from toy.high.part import X\n    return X\n")
    assert layer_violations(upward, rows) == [
        "toy/low.py (layer 0) imports toy.high.part (layer 1)"
    ]
    relative = make_toy(tmp_path / "c", "from .high import part\n")
    assert "toy/low.py (layer 0) imports toy.high (layer 1)" in layer_violations(relative, rows)
    sim = make_toy(tmp_path / "d", "import mujoco\n")
    assert layer_violations(sim, rows) == ["toy/low.py (sim-free) imports mujoco"]
    (upward / "stray.py").write_text("")
    assert "toy/stray.py is in no row of the layer table" in layer_violations(upward, rows)
