"""Minor-sign patterns as a user writes them: ``"123+,124-"``, ``"D123>0 D124<0"``, or a file of them."""
from __future__ import annotations

from pathlib import Path

from synth.errors import InputError
from synth.signs.combinatorics import label, parse_label


def parse_pattern(text: str, n: int, m: int, where: str = "pattern") -> dict[tuple[int, ...], int]:
    """Minor signs from text: ``"123+,124-"`` or ``"D123>0 D124<0"`` (commas, spaces or lines).

    For m ≥ 10 separate tendon numbers inside a label by '.', e.g. ``1.2.10+``.
    '#' starts a comment.

    >>> parse_pattern("12+, 13-", 2, 3)
    {(0, 1): 1, (0, 2): -1}
    """
    lines = [ln.split("#", 1)[0] for ln in text.splitlines()]
    toks = [t for t in " ".join(lines).replace(",", " ").replace(";", " ").split() if t]
    if not toks:
        raise InputError(f"{where}: no minor signs given; write e.g. \"123+,124-\" (1-based tendon numbers)", params=("pattern",))
    out: dict[tuple[int, ...], int] = {}
    for tok in toks:
        t = tok.strip()
        if t.endswith(">0"):
            lab, s = t[:-2], 1
        elif t.endswith("<0"):
            lab, s = t[:-2], -1
        elif t[-1:] in "+-":
            lab, s = t[:-1], (1 if t[-1] == "+" else -1)
        else:
            raise InputError(f"{where}: {tok!r} has no sign; end each minor with + or - (e.g. 123+) or write D123>0", params=("pattern",))
        try:
            S = parse_label(lab.replace(".", ","), m) if lab else ()
        except ValueError as e:
            raise InputError(f"{where}: {e}", params=("pattern",)) from None
        if len(S) != n:
            raise InputError(f"{where}: {tok!r} names {len(S)} tendon(s); a minor of a {n}-joint matrix has {n}", params=("pattern",))
        if S in out and out[S] != s:
            raise InputError(f"{where}: D{label(S, m)} is given both signs", params=("pattern",))
        out[S] = s
    return out


def pattern_arg(pattern, n: int, m: int):
    """A pattern given as a dict (returned as it is), labels, or the path of a file of labels; None stays None."""
    if pattern is None or isinstance(pattern, dict):
        return pattern
    looks_like_path = isinstance(pattern, str) and ("/" in pattern or pattern.endswith((".txt", ".pat")))
    def exists(text):            # a full pattern inline is longer than a file name may be (ENAMETOOLONG)
        try:
            return Path(text).exists()
        except OSError:
            return False
    if isinstance(pattern, Path) or (isinstance(pattern, str) and (exists(pattern) or looks_like_path)):
        from synth.problem.design import read_text_file

        p = Path(pattern)
        try:
            text = read_text_file(p, what="pattern file (labels like 123+,124-)")
        except InputError as e:
            raise InputError(f"pattern {e}", params=("pattern",)) from None
        return parse_pattern(text, n, m, where=f"pattern {p}")
    if isinstance(pattern, str):
        return parse_pattern(pattern, n, m)
    raise InputError(f"pattern: expected labels like \"123+,124-\" or a file, got {type(pattern).__name__}", params=("pattern",))
