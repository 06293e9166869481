"""Label votes: the detection scores a node got, summed per label; the most wins.

Detectors confuse similar categories now and then (a book seen as a box): a detection
fused into a node of another label is a vote, not a second object. The votes live in
`node.attributes["label_votes"]`, so they are saved with the graph.
"""

from __future__ import annotations

from curiousbot.graph.node import ObjectNode

LABEL_VOTES_KEY = "label_votes"


class LabelVotes:
    """A view of one node's votes (made from its label and score if it has none)."""

    def __init__(self, node: ObjectNode) -> None:
        self._node = node
        self.votes: dict[str, float] = node.attributes.setdefault(
            LABEL_VOTES_KEY, {node.label: float(node.score)}
        )

    @staticmethod
    def start(node: ObjectNode, label: str, score: float) -> None:
        """A new node's votes: its first detection's."""
        node.attributes[LABEL_VOTES_KEY] = {label: round(float(score), 4)}

    def add(self, label: str, score: float) -> None:
        self.votes[label] = round(self.votes.get(label, 0.0) + score, 4)

    def absorb(self, other: ObjectNode) -> None:
        """Add the votes of a node fused into this one (none if it has none)."""
        for label, score in other.attributes.get(LABEL_VOTES_KEY, {}).items():
            self.add(label, score)

    def winner(self) -> str:
        """The label with the most votes; a tie keeps the node's current label."""
        votes = self.votes
        return max(votes, key=lambda label: (votes[label], label == self._node.label))
