"""Evaluation and benchmark programs of anticipation_node (run with python -m)."""
