"""Stage 3 — search: SAT/SMT enumeration of sign patterns, with symmetry reduction."""
