"""curiousbot: interactive mobile exploration with an actionable 3D relational object graph."""

__version__ = "0.1.0"
