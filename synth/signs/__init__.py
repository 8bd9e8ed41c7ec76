"""Sign layer: exact arithmetic, minors, labels, chirotopes and their symmetry group."""
