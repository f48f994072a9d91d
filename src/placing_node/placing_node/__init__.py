"""Learning to place: stability features, SVMs and the multi-object placing ILP (thesis Ch. 7)."""
