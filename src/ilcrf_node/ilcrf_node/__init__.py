"""Infinite Latent CRF: hallucinated humans, object affordances, scene labelling and arrangement (thesis Ch. 3-5)."""
