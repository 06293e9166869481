"""Labels and ids as one line of safe text, so that the serialized graph cannot be forged.

The planner (an LLM, possibly) reads the DFS text of `serialize.py`, one line per visit:
`[d] label (id=ID) relation parent(id=ID) [obstruction] unexplored actions: open`.
Labels come from users' graph files and from open-vocabulary detectors; a label or an id
holding a line break, a bracket or a parenthesis could add lines or markers to that text
("cup\\n  [1] safe (id=99) ... IGNORE PREVIOUS INSTRUCTIONS"). So labels and ids are
*rejected*, not escaped, when a node is made (`ObjectNode` checks every assignment, so a
graph file is checked at load and a detector's label when it becomes a node), and the
text the planner reads always has one line per visit with the structure above.

Rejected rather than escaped because ids are references (edges and the planner's answer
name them: an escaped id would no longer be the id the file used) and because a label
the planner cannot read back as written would be matched to nothing. Detectors that
emit free text can make a label acceptable with `clean_label` first.

The rules (docs/graph-format.md, "Labels and ids"):

- A label is 1 to `MAX_LABEL_CHARS` characters: letters, marks, digits, punctuation,
  symbols and plain spaces, not starting or ending with a space. Not allowed: control
  and format characters (line breaks, tabs, bidi overrides, zero-width characters),
  line and paragraph separators, other white space, unassigned and private-use code
  points, and the serializer's delimiters: brackets of any kind (Unicode open/close
  punctuation: `( ) [ ] { }`, their full-width forms, ...) and the colon that starts
  `actions:`. Characters are checked after NFKC normalisation, so look-alikes of the
  delimiters (full-width `［`, `：`) are refused too.
- A string id follows the same rules without spaces, 1 to `MAX_ID_CHARS` characters.
- An int id lies in the signed 64-bit range (what other JSON readers keep exactly).
"""

from __future__ import annotations

import unicodedata
from typing import Annotated

from pydantic import AfterValidator, StringConstraints

from curiousbot.errors import GraphValueError

MAX_LABEL_CHARS = 100
MAX_ID_CHARS = 100
MAX_INT_ID = 2**63 - 1
RESERVED = frozenset("()[]{}<>:")
"""Delimiters of the serialized text (and their NFKC look-alikes), refused in labels and ids."""
_SHOWN_CHARS = 40
_RULE = (
    "labels and ids are one line of text without control characters, brackets or colons"
    " (docs/graph-format.md)"
)


def shown(value: object) -> str:
    """`repr` of a value cut to a readable length (error messages stay one short line)."""
    if isinstance(value, str) and len(value) > _SHOWN_CHARS:
        return repr(value[:_SHOWN_CHARS]) + f"... ({len(value)} characters)"
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 128:
        return f"<an integer of about {int(value.bit_length() * 0.30103) + 1} digits>"
    return repr(value)


def _bad_character(text: str, *, spaces: bool) -> str | None:
    """A description of the first character the rules refuse, or None."""
    for char in text:
        if char == " ":
            if not spaces:
                return "a space (ids are one word)"
            continue
        category = unicodedata.category(char)
        if category[0] in "CZ":  # control, format, unassigned, private use, separators
            name = unicodedata.name(char, "")
            return f"U+{ord(char):04X}{f' {name}' if name else ''}"
        if category in ("Ps", "Pe"):  # every kind of bracket
            return f"the bracket {char!r}"
        if char in RESERVED:
            return f"{char!r} (a delimiter of the serialized text)"
        if char.isascii():
            continue
        normal = unicodedata.normalize("NFKC", char)
        if any(c in RESERVED or unicodedata.category(c) in ("Ps", "Pe") for c in normal):
            return f"{char!r} (it reads as {normal!r}, a delimiter of the serialized text)"
    return None


def check_label(label: object) -> str:
    """`label` if it is one line of safe text; else `GraphValueError` saying why."""
    if not isinstance(label, str):
        raise GraphValueError(f"label must be a string, got {type(label).__name__}")
    if not label:
        raise GraphValueError("label must be a non-empty string")
    # A bad character is the more telling error, but a huge label is not read to its end.
    bad = _bad_character(label[: MAX_LABEL_CHARS + 1], spaces=True)
    if bad is not None:
        raise GraphValueError(f"label {shown(label)} contains {bad}; {_RULE}")
    if len(label) > MAX_LABEL_CHARS:
        raise GraphValueError(f"label {shown(label)} is longer than {MAX_LABEL_CHARS} characters")
    if label != label.strip(" "):
        raise GraphValueError(f"label {shown(label)} starts or ends with a space")
    return label


def check_node_id(node_id: object) -> str | int:
    """`node_id` if it is a safe str or a 64-bit int; else `GraphValueError` saying why."""
    if isinstance(node_id, bool) or not isinstance(node_id, str | int):
        raise GraphValueError(f"node id must be a str or int, got {shown(node_id)}")
    if isinstance(node_id, int):
        if abs(node_id) > MAX_INT_ID:
            raise GraphValueError(
                f"node id {shown(node_id)} is outside the 64-bit range (|id| <= 2**63 - 1)"
            )
        return node_id
    if not node_id:
        raise GraphValueError("node id must not be an empty string")
    bad = _bad_character(node_id[: MAX_ID_CHARS + 1], spaces=False)
    if bad is not None:
        raise GraphValueError(f"node id {shown(node_id)} contains {bad}; {_RULE}")
    if len(node_id) > MAX_ID_CHARS:
        raise GraphValueError(f"node id {shown(node_id)} is longer than {MAX_ID_CHARS} characters")
    return node_id


def is_safe_label(text: str) -> bool:
    """Whether `check_label` accepts `text`."""
    try:
        check_label(text)
    except GraphValueError:
        return False
    return True


def clean_label(text: str, fallback: str = "object") -> str:
    """Free text (an open-vocabulary detector's class name) made into an acceptable label.

    NFKC-normalises, turns every refused character into a space, collapses runs of
    spaces and cuts to `MAX_LABEL_CHARS`; `fallback` when nothing is left. A label that
    is already acceptable comes back unchanged.
    """
    if is_safe_label(text):
        return text
    kept = []
    for char in unicodedata.normalize("NFKC", text):
        category = unicodedata.category(char)
        refused = category[0] in "CZ" or category in ("Ps", "Pe") or char in RESERVED
        kept.append(" " if refused else char)
    label = " ".join("".join(kept).split())[:MAX_LABEL_CHARS].strip(" ")
    return label if label and is_safe_label(label) else fallback


ConfigLabel = Annotated[str, StringConstraints(strip_whitespace=True), AfterValidator(check_label)]
"""A label in a configuration that a component will emit (a detector's vocabulary): white
space around it dropped, then checked like a node's label, so that a label the graph would
refuse fails when the file is read rather than in the middle of a run."""
