"""Stage 1 — the problem: design files, limits, exact matrices, the validated problem spec."""
