"""Stage 6 — report: text, figures and MuJoCo models of results."""
