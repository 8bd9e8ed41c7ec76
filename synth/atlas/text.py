"""Text summary lines of an atlas (for ``synth patterns --realise``)."""
from __future__ import annotations


def _n(k: int, word: str) -> str:
    return f"{k:,} {word}{'' if k == 1 else 'es' if word.endswith('s') else 's'}"


def atlas_rows(atlas, certificates=None) -> list[tuple[str, str]]:
    """(key, value) rows: realisable, refuted, undecided (classes and labelled patterns), files."""
    rows = [
        ("realisable", (f"{_n(atlas.realisable_classes, 'class')} ({atlas.realisable_count:,} labelled): "
                        "exact integer matrices, every minor sign checked")),
        ("refuted", (f"{_n(atlas.nonrealisable_classes, 'class')} ({atlas.nonrealisable_count:,} labelled): "
                     "no real matrix has their signs (certificates checked exactly)")),
    ]
    und = atlas.undecided_classes
    cut = getattr(atlas, "cut_by_time", 0)
    why = "" if not und else (f" — {cut:,} cut short by the time limit, {und - cut:,} neither realised nor "
                              "refuted within the limits" if cut else
                              " — neither realised nor refuted within the limits")
    rows.append(("undecided", f"{_n(und, 'class')} ({atlas.undecided_count:,} labelled){why}"))
    verdict = ("complete: every class decided" if atlas.complete else
               f"INCOMPLETE: the classification stopped after {_n(atlas.classes, 'class')}; the counts above "
               "are of the classes reached, not totals" if not atlas.classification_complete else
               "INCOMPLETE: some classes undecided")
    rows.append(("atlas", f"{verdict}, {atlas.elapsed:.2f} s"))
    if certificates is not None:
        rows.append(("certificates", f"{atlas.written:,} files in {certificates}/ (check: synth certify FILE)"))
    return rows
