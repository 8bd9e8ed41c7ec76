"""Stage 5 — verify: exact, independent re-checks of every claim (certificates, minor signs, levels)."""
