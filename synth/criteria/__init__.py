"""Stage 2 — criteria: Boolean conditions on minor signs (the paper's, generated; and the exact one)."""
