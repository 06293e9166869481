"""Identifiers are spelled American (the CLI contract `serialize` fixed the choice): a scan
of every name the package defines or uses, word by word, for British spellings."""

from __future__ import annotations

import ast
import re
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "curiousbot"

# British forms (whole words, or stems: "normalis" catches normalise, normalised, ...).
BRITISH_WORDS = {"colour", "colours", "centre", "centres", "grey", "metre", "metres"}
BRITISH_WORDS |= {"neighbour", "neighbours", "neighbourhood", "behaviour", "favour"}
BRITISH_WORDS |= {"labelled", "labelling", "modelled", "travelled", "cancelled", "litre"}
BRITISH_STEMS = ("normalis", "optimis", "initialis", "localis", "serialis", "visualis")
BRITISH_STEMS += ("organis", "recognis", "realis", "minimis", "maximis", "summaris", "analys")
BRITISH_STEMS += ("relocalis", "discretis", "parametris", "randomis", "colouris")


# Names other libraries chose (bosdyn-api's protobuf enums); ours follow the rule.
EXTERNAL = {
    "STATUS_TRAJECTORY_CANCELLED",
    "PIXEL_FORMAT_GREYSCALE_U8",
    "PIXEL_FORMAT_GREYSCALE_U16",
}
NOT_BRITISH = {"optimistic"}  # matches a stem, is the same word in both spellings


def words(identifier: str) -> list[str]:
    """The lowercase words of a snake_case, CamelCase or UPPER_CASE identifier."""
    spaced = re.sub(r"(?<=[a-z0-9])(?=[A-Z])", "_", identifier)
    return [w.lower() for w in spaced.split("_") if w]


def is_british(word: str) -> bool:
    if word in NOT_BRITISH:
        return False
    return word in BRITISH_WORDS or word.startswith(BRITISH_STEMS)


def identifiers(tree: ast.AST) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.add(node.name)
        elif isinstance(node, ast.Name):
            names.add(node.id)
        elif isinstance(node, ast.Attribute):
            names.add(node.attr)
        elif isinstance(node, ast.arg | ast.keyword) and node.arg:
            names.add(node.arg)
        elif isinstance(node, ast.alias):
            names.add(node.asname or node.name.split(".")[-1])
    return names


def test_the_word_check_knows_both_spellings() -> None:
    assert words("_pair_by_neighbourhood") == ["pair", "by", "neighbourhood"]
    assert words("MillimetreDepth") == ["millimetre", "depth"] and words("_GREY") == ["grey"]
    assert all(map(is_british, ("centre", "grey", "normalised", "neighbourhood")))
    assert not any(map(is_british, ("center", "gray", "normalized", "neighborhood", "noise")))


def test_package_identifiers_are_american() -> None:
    british = []
    for path in sorted(PACKAGE.rglob("*.py")):
        names = identifiers(ast.parse(path.read_text(encoding="utf-8")))
        found = sorted(n for n in names if n not in EXTERNAL and any(map(is_british, words(n))))
        if found:
            british.append(f"{path.relative_to(PACKAGE.parent)}: {', '.join(found)}")
    assert not british, "\n".join(british)
