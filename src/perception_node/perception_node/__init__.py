"""Segments RGB-D point clouds into surface segments and computes the Cornell segment features (thesis Sec. 2.1)."""
