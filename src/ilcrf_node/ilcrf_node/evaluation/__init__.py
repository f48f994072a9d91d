"""Evaluation, benchmark and model-building programs (``python -m ilcrf_node.evaluation.<name> --help``)."""
