"""The root configuration of the exploration pipeline: one typed object, one YAML file.

`ExplorerConfig` nests the settings of every stage (detector, SLAM, graph constructor,
voxel map, planner) and of the loop (the look-around survey), each with the paper's values
as defaults (ours where the paper gives none). `load_config(path)` reads a YAML file, with
errors naming the file and the field; `config_to_yaml(config)` writes the complete file
(what `curiousbot config` prints); `with_overrides` applies command-line options.

Detectors are named components, each with its own settings under
`detector.settings.<name>`, checked against the `Components` the caller can build
(`curiousbot.components`; the simulator adds `sim`), so every function here takes them.
Secrets (an LLM `api_key`) are never written out: give them through the environment.
See docs/configuration.md.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping
from enum import Enum
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, Field, SecretStr, ValidationError

from curiousbot.agent import SurveyConfig
from curiousbot.components import Components
from curiousbot.errors import ConfigError
from curiousbot.exploration import LoopConfig
from curiousbot.inputs import load_yaml
from curiousbot.mapping import VoxelMapConfig, VoxelMapError, check_voxel_map_config
from curiousbot.perception import GraphConstructorConfig
from curiousbot.planning.factory import PlanningConfig, check_planning_config, planner_name
from curiousbot.skills.library import SkillsConfig
from curiousbot.skills.navigation import NavigationConfig
from curiousbot.slam import SlamConfig

HEADER = "# curiousbot configuration: every field is optional (`curiousbot config` prints all)\n"


class DetectorConfig(BaseModel):
    """Which detector the pipeline runs, and the settings of each detector by name."""

    model_config = ConfigDict(extra="forbid")

    name: str = Field("sim", description="A detector of the components: sim, ultralytics.")
    settings: dict[str, dict[str, Any]] = Field(
        default_factory=dict, description="Detector name -> its settings (defaults filled in)."
    )


class ExplorerConfig(BaseModel):
    """Everything `build_explorer` needs besides the robot (see the module docstring)."""

    model_config = ConfigDict(extra="forbid")

    detector: DetectorConfig = Field(default_factory=DetectorConfig)
    slam: SlamConfig = Field(default_factory=SlamConfig)
    constructor: GraphConstructorConfig = Field(default_factory=GraphConstructorConfig)
    voxel_map: VoxelMapConfig = Field(default_factory=VoxelMapConfig)
    planning: PlanningConfig = Field(default_factory=PlanningConfig)
    survey: SurveyConfig = Field(default_factory=SurveyConfig)
    loop: LoopConfig = Field(default_factory=LoopConfig)
    navigation: NavigationConfig = Field(default_factory=NavigationConfig)
    skills: SkillsConfig = Field(default_factory=SkillsConfig)

    def detector_settings(self) -> dict[str, Any]:
        """The settings of the chosen detector (empty: its defaults)."""
        return dict(self.detector.settings.get(self.detector.name, {}))


def _describe(exc: ValidationError, prefix: str = "") -> str:
    """The first problem of a validation error as `field.path: message`."""
    first = exc.errors()[0]
    path = prefix
    for part in first["loc"]:
        path += f"[{part}]" if isinstance(part, int) else (f".{part}" if path else str(part))
    message = first["msg"].removeprefix("Value error, ")
    if first["type"] == "extra_forbidden":
        message = "unknown field"
    elif isinstance(first.get("input"), str | int | float | bool):
        message += f", got {first['input']!r}"
    return f"{path}: {message}" if path else message


def _complete(config: ExplorerConfig, components: Components) -> ExplorerConfig:
    """The config with every detector's settings validated and their defaults filled in;
    NaN and infinity refused anywhere (a bound such as `gt=0` lets infinity through), then
    what the stages would refuse when built (`_check_stages`)."""
    try:
        components.detector(config.detector.name)
    except ConfigError as exc:
        raise ConfigError(f"detector.name: {exc}") from None
    settings: dict[str, dict[str, Any]] = {}
    for name in config.detector.settings:
        if name not in components.detectors:
            known = ", ".join(components.detectors)
            raise ConfigError(f"detector.settings.{name}: unknown detector; valid: {known}")
    for name, spec in components.detectors.items():
        try:
            model = spec.config.model_validate(config.detector.settings.get(name, {}))
        except ValidationError as exc:
            raise ConfigError(_describe(exc, f"detector.settings.{name}")) from None
        settings[name] = _plain(model)
    complete = config.model_copy(
        update={"detector": config.detector.model_copy(update={"settings": settings})}
    )
    found = _first_non_finite(complete.model_dump())
    if found is not None:
        raise ConfigError(f"{found[0]}: must be a finite number, got {found[1]}")
    _check_stages(complete)
    return complete


def _check_stages(config: ExplorerConfig) -> None:
    """What the stages would refuse only when built, as `ConfigError` naming the field (so
    that a file's error names it too, and `curiousbot config --config FILE` finds it)."""
    try:
        check_voxel_map_config(config.voxel_map)
    except VoxelMapError as exc:
        raise ConfigError(f"voxel_map: {exc}") from None
    check_planning_config(config.planning)


def parse_config(data: Any, components: Components, source: str = "config") -> ExplorerConfig:
    """Validate a parsed YAML document (None: all defaults); errors name `source` and field."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(
            f"{source}: expected a mapping at the top level, got {type(data).__name__}"
        )
    try:
        return _complete(ExplorerConfig.model_validate(data), components)
    except ValidationError as exc:
        raise ConfigError(f"{source}: {_describe(exc)}") from None
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None


def _first_non_finite(data: Any) -> tuple[str, float] | None:
    """(field path, value) of the first NaN or infinite number in a dumped config, or None.

    Checked once over the whole configuration rather than field by field: a bound such
    as `gt=0` lets infinity through, and every stage would fail on it only when built."""
    stack: list[tuple[str, Any]] = [("", data)]
    while stack:
        path, value = stack.pop()
        if isinstance(value, dict):
            items = [(f"{path}.{key}" if path else str(key), v) for key, v in value.items()]
            stack.extend(reversed(items))
        elif isinstance(value, list | tuple):
            stack.extend(reversed([(f"{path}[{i}]", v) for i, v in enumerate(value)]))
        elif isinstance(value, float) and not math.isfinite(value):
            return path, value
    return None


def load_config(path: str | Path, components: Components) -> ExplorerConfig:
    """Read and validate a YAML configuration file (see the module docstring); the file is
    read as scene files are (`curiousbot.inputs`: duplicate keys and deep nesting refused)."""
    data = load_yaml(path, ConfigError, "configuration")
    return parse_config(data, components, source=str(path))


def _plain(value: Any) -> Any:
    """JSON/YAML-ready values: models and mappings as dicts, tuples as lists; secrets left
    out (None) so that a written file never holds them."""
    if isinstance(value, BaseModel):
        return {name: _plain(getattr(value, name)) for name in type(value).model_fields}
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, SecretStr):
        return None
    if isinstance(value, Enum):
        return value.value
    if isinstance(value, Path):
        return str(value)
    return value


class _Dumper(yaml.SafeDumper):
    """Block style, but lists of plain values on one line (`iterations: [6, 8]`)."""


def _represent_list(dumper: yaml.SafeDumper, data: list[Any]) -> yaml.Node:
    flat = all(v is None or isinstance(v, str | int | float | bool) for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flat)


_Dumper.add_representer(list, _represent_list)


def config_to_yaml(config: ExplorerConfig, components: Components) -> str:
    """The complete YAML file of `config`, every detector of `components` with its settings
    filled in; `load_config` reads it back to an equal config."""
    complete = _complete(config, components)
    return HEADER + yaml.dump(_plain(complete), Dumper=_Dumper, sort_keys=False, width=96)


def config_to_dict(config: ExplorerConfig) -> dict[str, Any]:
    """Every setting as plain JSON/YAML values; secrets left out (None)."""
    data = _plain(config)
    assert isinstance(data, dict)
    return data


def config_fingerprint(config: ExplorerConfig) -> str:
    """A short hash of every setting (secrets left out): tells whether two runs share one."""
    text = json.dumps(config_to_dict(config), sort_keys=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def with_overrides(
    config: ExplorerConfig, overrides: Mapping[str, Any], components: Components
) -> ExplorerConfig:
    """`config` with `overrides` applied: dotted field paths -> values (None: left as is).

    What command-line options do (`--planner` is `planning.planner`); errors name the field.
    """
    data = config.model_dump()
    for path, value in overrides.items():
        if value is None:
            continue
        if path == "planning.planner":
            value = planner_name(str(value))  # the planners' own message for a bad name
        node = data
        *parents, leaf = path.split(".")
        for key in parents:
            node = node.setdefault(key, {})
        node[leaf] = value.model_dump() if isinstance(value, BaseModel) else value
    try:
        return _complete(ExplorerConfig.model_validate(data), components)
    except ValidationError as exc:
        raise ConfigError(_describe(exc)) from None
