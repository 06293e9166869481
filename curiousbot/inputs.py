"""Files a user hands in (scene and configuration YAML, graph JSON): read with every failure
one error naming the file, whatever the file holds.

`read_text(path, error, what)` reads UTF-8 text: a missing file, a folder, text that is
not UTF-8, a file over a size limit and any other failure to read become `error`
("<path>: file not found", ...).
`load_yaml(path, error, what)` reads a YAML document with YAML's safe loader (tags stay
the safe loader's: `!!python/...` is refused), refusing with one line naming the file what
YAML itself would accept silently or end in a traceback:

- a key given twice in one mapping (YAML would keep the last one silently);
- flow collections (`[`, `{`) nested more than `MAX_FLOW_NESTING` deep, checked before
  PyYAML's scanner, which is quadratic in the depth (3 s at 20,000);
- block nesting deep enough to reach Python's recursion limit (`RecursionError`);
- integers of more than 4300 digits (Python's conversion limit) and impossible dates
  (`2001-02-30`): the `ValueError`s PyYAML's constructors let through, with their place;
- files over `MAX_YAML_BYTES`;
- every other YAML error, as one line with the line and column (PyYAML's own text spans
  4-8 lines).

The counterpart of `curiousbot.outputs`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from curiousbot.errors import CuriousbotError


def _shown(value: object) -> str:
    # Imported here: the graph package reads its files through this module.
    from curiousbot.graph.safe_text import shown

    return shown(value)


MAX_FLOW_NESTING = 100
"""Deepest `[`/`{` nesting read (PyYAML's scanner slows down quadratically beyond)."""

MAX_YAML_BYTES = 16 * 1024 * 1024
"""Largest YAML file read (scenes and configurations are a few kB; a path like /dev/zero
would otherwise be read until memory runs out)."""


def read_text(
    path: str | Path,
    error: type[CuriousbotError],
    what: str = "file",
    max_bytes: int | None = None,
) -> str:
    """The UTF-8 text of `path` (line ends made newlines, as text mode does); `error` naming
    the file when it cannot be read as such (`what` names the kind of file: "scene file")
    or holds more than `max_bytes` (None: no limit)."""
    path = Path(path)
    try:
        with path.open("rb") as handle:
            data = handle.read() if max_bytes is None else handle.read(max_bytes + 1)
    except FileNotFoundError:
        raise error(f"{path}: file not found") from None
    except IsADirectoryError:
        raise error(f"{path}: is a folder, not a {what}") from None
    except (OSError, ValueError) as exc:  # ValueError: a NUL byte in the path
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
        raise error(f"{_shown(str(path))}: cannot read ({reason})") from None
    if max_bytes is not None and len(data) > max_bytes:
        raise error(f"{path}: larger than {max_bytes} bytes; not a {what}")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    return text.replace("\r\n", "\n").replace("\r", "\n")


class _UniqueKeyLoader(yaml.SafeLoader):
    """YAML's safe loader, refusing duplicate keys (YAML would keep the last silently)."""

    def construct_mapping(self, node: yaml.Node, deep: bool = False) -> dict[Any, Any]:
        if isinstance(node, yaml.MappingNode):
            seen: dict[Any, yaml.Node] = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=deep)
                try:
                    first = seen.setdefault(key, key_node)
                except TypeError:
                    continue  # unhashable: the base class reports it
                if first is not key_node:
                    raise yaml.constructor.ConstructorError(
                        None,
                        None,
                        f"duplicate key {_shown(key)} (first on line {first.start_mark.line + 1})",
                        key_node.start_mark,
                    )
        return super().construct_mapping(node, deep=deep)  # type: ignore[arg-type]

    def construct_object(self, node: yaml.Node, deep: bool = False) -> Any:
        """The base class's, with a value Python cannot hold (`int()` of over 4300 digits,
        `datetime(2001, 2, 30)`) a YAML error at the value's place, not a `ValueError`."""
        try:
            return super().construct_object(node, deep=deep)
        except ValueError as exc:
            raise yaml.constructor.ConstructorError(
                None, None, f"cannot read the value: {_value_problem(exc)}", node.start_mark
            ) from None


def _value_problem(exc: ValueError) -> str:
    """A `ValueError`'s first clause, as one line (Python's int limit adds advice after ';')."""
    return " ".join(str(exc).split(";")[0].split())


def flow_nesting(text: str) -> int:
    """How deeply flow collections (`[...]`, `{...}`) nest, outside quotes and comments
    (counted up to just over `MAX_FLOW_NESTING`)."""
    depth = deepest = 0
    quote = ""
    previous = "\n"
    for char in text:
        if quote:
            if char == quote or (char == "\n" and quote == "#"):
                quote = ""
        elif char in "\"'":
            quote = char
        elif char == "#" and previous in " \t\n":
            quote = "#"
        elif char in "[{":
            depth += 1
            deepest = max(deepest, depth)
            if deepest > MAX_FLOW_NESTING:
                break
        elif char in "]}":
            depth -= 1
        previous = char
    return deepest


def yaml_problem(exc: yaml.YAMLError) -> str:
    """A YAML error as one line: where, and what (PyYAML's own text spans 4-8 lines)."""
    if isinstance(exc, yaml.MarkedYAMLError) and exc.problem_mark is not None:
        mark = exc.problem_mark
        problem = " ".join(str(exc.problem or exc.context or "syntax error").split())
        return f"line {mark.line + 1}, column {mark.column + 1}: {problem}"
    return " ".join(str(exc).split())


def parse_yaml(text: str, source: str, error: type[CuriousbotError], what: str) -> Any:
    """The YAML document in `text` (see the module docstring); errors start with `source`
    and name `what` the document is ("scene")."""
    if flow_nesting(text) > MAX_FLOW_NESTING:
        raise error(
            f"{source}: not valid YAML for a {what} (nested too deeply: more than"
            f" {MAX_FLOW_NESTING} levels of [ and {{)"
        )
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)  # a SafeLoader subclass
    except yaml.YAMLError as exc:
        raise error(f"{source}: not valid YAML ({yaml_problem(exc)})") from None
    except RecursionError:
        raise error(f"{source}: not valid YAML for a {what} (nested too deeply)") from None
    except ValueError as exc:  # a value outside any node's construction (none known)
        raise error(
            f"{source}: not valid YAML for a {what} (cannot read a value: {_value_problem(exc)})"
        ) from None


def load_yaml(path: str | Path, error: type[CuriousbotError], what: str) -> Any:
    """The YAML document of the file `path`, `what` naming it in errors ("scene")."""
    text = read_text(path, error, f"{what} file", max_bytes=MAX_YAML_BYTES)
    return parse_yaml(text, str(path), error, what)
