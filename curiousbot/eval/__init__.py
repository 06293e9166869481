"""Evaluation: runs in the simulator scored against its ground truth."""
