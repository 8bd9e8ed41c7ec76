"""CLI commands: each module has ``register(subparsers)`` and sets ``func``.

The CLI is thin: every command calls library functions and prints their
result objects as text or JSON.
"""
