"""Evaluation and benchmark programs of placing_node (run with ``python -m``)."""
