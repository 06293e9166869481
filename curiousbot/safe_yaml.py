"""Reading a YAML document that a user wrote (scene files, configuration files) safely.

`yaml.safe_load` alone ends some hostile documents in a traceback or accepts them
silently. `parse_yaml(text, source, error)` refuses each of them with one line naming
`source` (the file):

- duplicate keys in one mapping (YAML would keep the last one silently);
- flow collections (`[`, `{`) nested more than `MAX_FLOW_NESTING` deep, checked before
  PyYAML's scanner, which is quadratic in the depth (3 s at 20,000);
- block nesting deep enough to reach Python's recursion limit (`RecursionError`);
- integers of more than 4300 digits (Python's conversion limit) and impossible dates
  (`2001-02-30`): the `ValueError`s PyYAML's constructors let through;
- every other YAML error, as one line with the place (PyYAML's own text spans 4-8 lines).

Tags stay the safe loader's: `!!python/...` is refused.
"""

from __future__ import annotations

from typing import Any

import yaml

from curiousbot.errors import CuriousbotError

MAX_FLOW_NESTING = 100
"""Deepest `[`/`{` nesting read (PyYAML's scanner is quadratic in it: 3 s at 20,000)."""
_SHOWN_CHARS = 60


def shown(value: object) -> str:
    """`repr` cut to a readable length, so that an error stays one short line."""
    text = repr(value)
    if len(text) <= _SHOWN_CHARS:
        return text
    return f"{text[: _SHOWN_CHARS - 3]}... ({len(str(value))} characters)"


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
                        f"duplicate key {shown(key)} (first on line {first.start_mark.line + 1})",
                        key_node.start_mark,
                    )
        return super().construct_mapping(node, deep=deep)  # type: ignore[arg-type]


def flow_nesting(text: str) -> int:
    """How deeply flow collections (`[...]`, `{...}`) nest, outside quotes and comments
    (counting stops once past `MAX_FLOW_NESTING`)."""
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
    """A YAML error as one line: where, and what."""
    if isinstance(exc, yaml.MarkedYAMLError) and exc.problem_mark is not None:
        mark = exc.problem_mark
        problem = " ".join(str(exc.problem or exc.context or "syntax error").split())
        return f"line {mark.line + 1}, column {mark.column + 1}: {problem}"
    return " ".join(str(exc).split())


def parse_yaml(text: str, source: str, error: type[CuriousbotError]) -> Any:
    """The document in `text`; every problem raises `error` with one line naming `source`."""
    if flow_nesting(text) > MAX_FLOW_NESTING:
        raise error(
            f"{source}: not valid YAML (nested too deeply: more than {MAX_FLOW_NESTING}"
            " levels of [ and {)"
        )
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)  # a SafeLoader subclass
    except yaml.YAMLError as exc:
        raise error(f"{source}: not valid YAML ({yaml_problem(exc)})") from None
    except RecursionError:
        raise error(f"{source}: not valid YAML (nested too deeply)") from None
    except ValueError as exc:  # int() over 4300 digits, datetime(2001, 2, 30), ...
        reason = " ".join(str(exc).split(";")[0].split())
        raise error(f"{source}: not valid YAML (a value cannot be read: {reason})") from None
