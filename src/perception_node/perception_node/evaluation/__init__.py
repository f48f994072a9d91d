"""Evaluation and benchmark programs of perception_node (``python -m perception_node.evaluation.<name>``)."""
