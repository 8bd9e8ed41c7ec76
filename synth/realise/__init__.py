"""Stage 4 — realise: numeric matrices with a given sign pattern and the largest margins."""
