"""Continuous takes: one recording holding many repetitions, and what cuts it into them."""
