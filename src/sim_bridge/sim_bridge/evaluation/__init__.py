"""Evaluation and benchmark programs of sim_bridge (run with ``python -m``)."""
