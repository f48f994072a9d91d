"""Evaluation and benchmark programs of perception_node.

Run as ``python -m perception_node.evaluation.<name> --help``.
"""
