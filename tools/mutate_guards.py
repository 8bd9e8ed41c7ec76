"""Mutation testing of the guards: every one-line mutant of the lines that decide a claim.

For every module that backs a claim, :data:`GUARDS` lists the guard lines (a function, or
the lines of a function that contain one of the given texts, each with the claim it decides)
and the test files that cover them. Every mutant of those lines is generated from the
syntax tree (:func:`mutants`):

* comparison operators swapped (``< <= > >= == !=`` each to the five others; ``is``/``is not``,
  ``in``/``not in``);
* off by one: integer constants ±1, the stop of a ``range(...)`` ±1, slice bounds ±1;
* ``and`` ↔ ``or``;
* negation removed (``not x`` → ``x``, ``-x`` → ``x``);
* a boolean returned (or the first item of a returned tuple) forced to True and to False,
  and ``True`` ↔ ``False`` constants;
* tolerances ×1000: float constants below 1 and the named tolerances (:data:`TOLERANCE_NAMES`).

Each mutant is applied to a *copy* of the package (``synth/`` and the tests copied to a
temporary folder, ``PYTHONPATH`` pointing there; the checkout is never touched) and the
module's test files are run with ``pytest -x`` and a timeout. The table printed gives, per
module, the mutants killed (a test failed), survived and timed out (counted as killed:
the tests did not pass), and the list of survivors — each with its reason from
:data:`EQUIVALENT` when it is equivalent (no claim can change), else marked NEW.

    nice -n 10 .venv/bin/python tools/mutate_guards.py              # every module, ~20 min
    .venv/bin/python tools/mutate_guards.py --module checks --list  # the mutants, not run

Not part of the default pytest run (``tests/test_mutate_guards.py`` tests the generator).
"""
from __future__ import annotations

import argparse
import ast
import copy
import os
import resource
import shutil
import signal
import sys
import tempfile
import time
from dataclasses import dataclass, field
from decimal import Decimal
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GUARD_TESTS = "tests/test_guards.py"


@dataclass(frozen=True)
class Guard:
    """Lines of ``function`` (a dotted name: ``Class.method``, ``outer.inner``; ``<module>`` for
    module-level statements, ``*`` for the whole module) that decide ``claim``: all of them, or
    those containing one of ``lines``."""

    function: str
    claim: str
    lines: tuple[str, ...] = ()


@dataclass(frozen=True)
class Module:
    path: str
    guards: tuple[Guard, ...]
    tests: tuple[str, ...]                 # test files; "file::-k expr" runs a selection
    notes: dict = field(default_factory=dict)


def G(function: str, claim: str, *lines: str) -> Guard:
    return Guard(function, claim, tuple(lines))


def T(group: str) -> str:
    return f"{GUARD_TESTS}::-k {group}"


#: The modules that back a claim, their guard lines and the tests that cover them. Fast paths whose
#: answer is re-checked by a guard listed here (the float LP's witness, the one-dimensional null
#: vector, the float vertex's pivots) are left out: a mutant there can only cost time.
GUARDS: tuple[Module, ...] = (
    Module("synth/verify/checks.py", (
        G("verify_fault_tolerance", "'B is k-fault tolerant' (every set of k survives, one of k+1 is fatal)"),
        G("verify_signs", "the minors have the pattern's signs (exact)", "(d > 0)", "if bad", "return Verification"),
        G("exact_minor_signs", "exact minor signs", "(d > 0)"),
        G("controllable_exact", "controllable / not, with an exact certificate"),
    ), (T("checks"),)),
    Module("synth/verify/certificates.py", (
        G("check_positive_null_vector", "a positive null vector: ξ > 0, Bξ = 0"),
        G("check_witness", "a witness: d ≠ 0, dᵀb_j ≤ 0"),
        G("positive_null_vector", "the certificate returned is verified", "return xi"),
        G("_positive_null_vector", "the LP's vertex made exact is verified", "if check_positive"),
        G("exact_positive_null", "exact LP decides positive spanning", "got[0]", "return xi"),
        G("exact_witness_by_lp", "exact LP witness", "got[0]", "return d"),
    ), (T("certificates"),)),
    Module("synth/verify/tolerance.py", (
        G("tolerance_text", "the printed ε is the certified lower bound", "ε =", "errors of at most"),
        G("radius_tolerance", "ε = min over cases of the exact r(λ)", "best_lo", "ToleranceReport(k", "if k < 0"),
        G("_ratio", "r(λ): the exact certified tolerance of one case"),
        G("_Case.step", "lo only rises to an exact r(λ), hi only falls to an exact need", "if r >", "if up[0]"),
        G("_upper", "the explicit perturbation makes F fatal (exact)", "need = max", "if any(", "Bp[i][j] =",
          "elif dot", "if wt"),
    ), (T("tolerance"),)),
    Module("synth/analysis/tensions.py", (
        G("produces", "a tension distribution produces τ (exact residual, limits, broken tendons)"),
        G("residual_rows", "the exact residual and the size of the terms", "acc +=", "mag +=", "abs(acc)"),
    ), (T("tensions"),)),
    Module("synth/tolerances.py", (
        G("<module>", "the residual tolerance of a tension distribution", "RESIDUAL_TOL ="),
    ), (T("tensions"),)),
    Module("synth/analysis/capacity.py", (
        G("_flat_radius", "the capacity when the remaining columns are flat", "t_min == 0", "return min", "if d == 0"),
        G("capacity_profile", "per-failure-set capacity and its minimum",
          "rows", "_flat_radius", "RADIUS_ZERO", "worst =", "asked"),
    ), (T("capacity"),)),
    Module("synth/analysis/lp.py", (
        G("analyse_lp.survives", "a survival proved exactly or counted as float-only"),
        G("analyse_lp", "the LP method's level, fatal set and how the lower side rests",
          "lower =", "float_only", "if not ok", "if found is None", "fatal, fy", "check_witness",
          "controllable =", "level ="),
        G("_exact_fatal", "a fatal set with its exact witness", "vals[j]", "cands = [c", "return min"),
        G("_ExactSurvivors.certify", "an exact positive null vector of the remaining columns",
          "if all(", "len(pc) < len(G)", "not self.ok"),
    ), (T("lp"),)),
    Module("synth/analysis/analyse.py", (
        G("analyse", "level, fatal sets and certificates of the exact method",
          "controllable =", "fatal_from_counts", "check_positive_null_vector", "check_witness"),
        G("_witness", "the witness of a not-controllable matrix", "bad =", "return tuple(u"),
    ), (T("fatal or analyse"),)),
    Module("synth/signs/chirotope.py", (
        G("tolerance_of", "the fault-tolerance level from the hyperplane counts"),
        G("hyperplane_counts", "side counts of every hyperplane", "pos =", "neg =", "return Hyper"),
        G("fatal_from_counts", "the fatal sets listed and whether the list is complete",
          "limit", "smallest", "if not all_minimal", "covered[a", "new = [k"),
        G("fatal_sets", "no fatal set when B itself is not controllable"),
    ), (T("fatal or checks"),)),
    Module("synth/signs/minors.py", (
        G("compute_minors", "exact minor signs (a float sign trusted only far from zero)",
          "sure =", "signs[unsure]", "d = np.array", "if len(unsure)"),
        G("_exact_integer_dets", "exact integer determinants (a float rounded only when provably exact)",
          "fast =", "todo =", "big < 2"),
    ), (T("minors"),)),
    Module("synth/realise/api.py", (
        G("verified", "a realised matrix has the pattern's signs (exact)", "ver", "if pat"),
        G("realise", "nothing is realised without the exact check", "chosen", "verified("),
    ), (T("realise"),)),
    Module("synth/pipeline/bound.py", (
        G("_realise_and_verify", "the bound's matrix is verified at the level asked", "if r.ok", "v.ok", "level ="),
        G("minimum_tendons", "the bound is proved: failed patterns excluded, both sides",
          "be.block", "orbit", "m <= 9", "tried", "infeasible == m", "infeasible = m", "x is False", "x is None"),
    ), (T("bound"),)),
    Module("synth/atlas/check.py", (
        G("check_final_polynomial", "a final polynomial proves the pattern unrealisable"),
        G("check_gp_violation", "three GP terms of one sign"),
        G("gp_term_signs", "the GP terms' signs under the pattern", "out.append", "s1 == 0"),
    ), (T("atlas"),)),
    Module("synth/atlas/decide.py", (
        G("decide.matrix_found", "every matrix returned is checked exactly"),
        G("decide", "every certificate returned is checked exactly", ".ok", "if fp is not None", "if gp is not None"),
    ), (T("atlas"),)),
    Module("synth/models/mujoco.py", (
        G("*", "MuJoCo's rounding is zeroed, real moment arms kept", "B[np.abs(B) <= MOMENT_ZERO", "MOMENT_ZERO ="),
        G("snap_short", "a moment arm is read as a short decimal only within the model's precision",
          "ok =", "<= 22"),
        G("TendonModel.read_matrix", "a second actuator's column is the first's exact multiple", "ratio"),
    ), (T("mujoco"), "tests/test_models_trust.py::-k precision or exported or actuators_on_one")),
    Module("synth/models/precision.py", (
        G("assess", "a minor is decided only beyond the precision bound, or when 0 for every rounding"),
        G("level_bounds", "the level range covers every sign of the minors left open"),
        G("assess_batch", "a posture's status follows the single-posture rules"),
    ), ("tests/test_models_trust.py::-k precision or undecided or robust or exported or corner or bounds "
        "or actuators_on_one",)),
    Module("synth/numfmt.py", (
        G("_directed", "a printed bound is rounded towards safety (down for a guarantee, up for a bad bound)"),
        G("_fmt", "the rounding is applied to the exact value", "isinstance(q, float)", "decimals is not None"),
        G("_text", "the printed digits are the rounded value's", "exp +=", "x = exp", "-4 <= x", "exp >= 0",
          "-exp >= len"),
    ), ("tests/test_safe_rounding.py::-k fmt",)),
    Module("synth/report/mjcf_export.py", (
        G("read_back", "an export is accepted only when MuJoCo gives back B, its minor signs and its level",
          "raw[zero] != 0", "worst = max", "worst > EXPORT_RTOL", "differ =", "lvl != level", "== \"undecided\"",
          "rel[~zero] ="),
        G("export_mjcf.check", "nothing replaces the output unless the read back passes", "if not rb.ok"),
    ), ("tests/test_export_readback.py",)),
    Module("synth/distributed/split.py", (
        G("classify_prefix", "a task is complete only when its search is exhausted",
          "complete", "x is None", "x is False", "stopped ="),
    ), (T("split"),)),
    Module("synth/distributed/classify.py", (
        G("classify.merge", "a split classification is complete only when every task is", "complete =", "stopped ="),
    ), (T("split"),)),
)

#: Named tolerances (and every ``*_TOL``): a use on a guard line is mutated to ``(NAME * 1000)``.
TOLERANCE_NAMES = frozenset({"RESIDUAL_TOL", "SIGN_TRUST", "LP_TOL", "MOMENT_ZERO", "RADIUS_ZERO", "REL_GAP",
                             "MARGIN_KEEP", "SPAN_TOL"})

#: Attribute names swapped on guard lines (f-strings included: the printed number is a claim).
ATTRIBUTE_SWAPS = {"epsilon": "epsilon_upper", "epsilon_upper": "epsilon", "lo": "hi", "hi": "lo"}

#: Survivors that cannot change any claim: (module, text of the mutated line (a part of it), the mutations
#: ("before -> after", or "*" for every mutant of that line), why). A survivor no rule explains is NEW.
EQUIVALENT: tuple[tuple[str, str, tuple[str, ...] | str, str], ...] = (
    ('synth/verify/checks.py', 'if X.rank(B) == len(B):',
     ('X.rank(B) == len(B) -> X.rank(B) >= len(B)',),
     'rank B <= n, so >= n is == n'),
    ('synth/verify/checks.py', 'n, m = len(B), len(B[0])',
     ('0 -> -1',),
     'every row has m entries (a rectangular matrix is checked on input)'),
    ('synth/verify/checks.py', 'for F in combinations(range(m), claimed):',
     ('range(m) -> range(m + 1)',),
     'the extra sets hold the nonexistent tendon m: they break k-1 real tendons, implied by the k-sets'),
    ('synth/verify/checks.py', 'cands = [tuple(F) for F in (fatal or [])] or list(combinations(range(m), claimed + 1))',
     ('range(m) -> range(m + 1)',),
     'the extra sets break k real tendons, which survive (checked above): never taken as the fatal one'),
    ('synth/verify/checks.py', 'if len(F) != claimed + 1:',
     ('len(F) != claimed + 1 -> len(F) > claimed + 1',),
     'a smaller set claimed fatal: if it is fatal the first part already failed (a subset of a survivable set survives), else it is reported as leaving B controllable'),
    ('synth/verify/checks.py', 'if claimed + 1 <= m - n or claimed < 0:',
     ('claimed + 1 <= m - n -> claimed + 1 != m - n', 'claimed + 1 <= m - n -> claimed + 1 < m - n', 'claimed + 1 <= m - n or claimed < 0 -> True', '1 -> 0', '1 -> 2', 'claimed < 0 -> claimed != 0', 'claimed < 0 -> claimed <= 0', 'claimed < 0 -> claimed == 0', 'claimed < 0 -> claimed > 0', 'claimed < 0 -> claimed >= 0', '0 -> -1', '0 -> 1'),
     'skips or adds only the check that some set of k+1 >= m-n tendons is fatal, which cannot fail: n columns never positively span R^n (and m < n is never controllable)'),
    ('synth/analysis/lp.py', 'if not self.ok or not self.free:',
     ('not self.ok or not self.free -> not self.ok and (not self.free)', 'not self.ok or not self.free -> False'),
     'built only for a controllable B (rank n, m > n): ok is True and free is not empty'),
    ('synth/analysis/lp.py', 'if len(pc) < len(G):',
     ('len(pc) < len(G) -> len(pc) != len(G)',),
     'the rank of |G| forms is at most |G|'),
    ('synth/analysis/lp.py', 'if all(sum(a * b for a, b in zip(self.forms[j], xi)) > 0 for j in rest):',
     ('0 -> 1',),
     'stricter (> 1 implies > 0): can only leave a survival float-only, and the x10 scalings meet it'),
    ('synth/analysis/lp.py', 'cands = [c for c in cands if c[0]]',
     ('0 -> -1', '0 -> 1'),
     "an exact witness of a controllable B's remaining columns always has a tendon of F on its positive side: no candidate set is empty"),
    ('synth/analysis/lp.py', 'return min(cands, key=lambda c: (len(c[0]), c[0])) if cands else None',
     ('0 -> -1', '0 -> 1'),
     'chooses between exactly proved fatal sets by another order; a larger one is replaced by the lower side (sets of |F|-1), which is skipped only when the report says the lower bound rests on the MILP'),
    ('synth/analysis/lp.py', 'lower = "trivial" if len(fatal) == 1 else ("lp" if float_only else "exact")',
     ('len(fatal) == 1 -> len(fatal) <= 1',),
     'a controllable B has a nonempty fatal set: <= 1 is == 1'),
    ('synth/analysis/analyse.py', 'bad = np.flatnonzero(hc.spans & ((hc.pos == 0) | (hc.neg == 0)))',
     ('hc.pos == 0 -> hc.pos < 0', 'hc.pos == 0 -> hc.pos <= 0', '0 -> -1', '0 -> 1', 'hc.neg == 0 -> hc.neg < 0', 'hc.neg == 0 -> hc.neg <= 0'),
     'the witness is re-checked exactly by analyse (an internal error, never a claim, if it fails); counts are >= 0, so <= 0 is == 0'),
    ('synth/analysis/analyse.py', 'return tuple(u if hc.pos[s] == 0 else [-x for x in u])',
     ('hc.pos[s] == 0 -> hc.pos[s] <= 0',),
     'the witness is re-checked exactly by analyse (an internal error, never a claim, if it fails); counts are >= 0, so <= 0 is == 0'),
    ('synth/verify/certificates.py', 'return len(xi) == len(B[0])',
     ('0 -> -1',),
     'every row has m entries (a rectangular matrix is checked on input)'),
    ('synth/verify/certificates.py', 'if check_positive_null_vector(B, xi):',
     "*",
     "the caller re-checks the vector exactly (positive_null_vector returns None otherwise): at worst a certificate is lost (an internal error or 'uncertified'), never a wrong one accepted"),
    ('synth/verify/certificates.py', 'if got is None or got[0] <= 0:',
     "*",
     'with an optimum t <= 0 the vertex gives no positive ξ (or d ≠ 0 with Σdᵀb_j < 0), and the exact check on the next line returns None'),
    ('synth/verify/tolerance.py', 'if num <= 0 or den == 0:',
     "*",
     "a mixture that fails a row gives r <= 0, and lo only ever rises (r > lo): returning 0 or a value <= 0 is the same; den = 0 implies num = 0 (no column of the row's support has weight)"),
    ('synth/verify/tolerance.py', 'best = r if best is None or r < best else best',
     ('r < best -> r <= best',),
     'equal values: the same minimum'),
    ('synth/verify/tolerance.py', 'return best if best is not None else Fraction(0)',
     "*",
     'rows is empty only when every remaining column is zero, i.e. level -1, where no case is built'),
    ('synth/verify/tolerance.py', 'return ToleranceReport(k, None, None, None, None, None, None, None, None, 0',
     "*",
     'the case count of a design with no level (no ε): reported as 0 cases, not printed with a bound'),
    ('synth/verify/tolerance.py', 'if r > self.lo:',
     "*",
     'lo is always the exact r(λ) of some mixture, each a certified bound: keeping a smaller one stays certified (the bisection raises it again; the tests check ε against the exact corners and the tightness)'),
    ('synth/verify/tolerance.py', 'if up[0] is not None and (self.hi is None or up[0] < self.hi):',
     "*",
     "every hi is an exactly checked perturbation (yᵀb'_j <= 0, re-checked): another one only changes the tightness, which the tests check (ε_up − ε <= 2e-6 ε_up)"),
    ('synth/verify/tolerance.py', 'if wt > 0:',
     ('wt > 0 -> wt != 0',),
     'wt >= 0: != 0 is > 0'),
    ('synth/verify/tolerance.py', 'elif dot > 0:',
     "*",
     "wt = 0 means y vanishes on column j's support, so dot = 0: the branch never runs"),
    ('synth/verify/tolerance.py', 'if any(sum(y[i] * Bp[i][j] for i in range(n)) > 0 for j in cols):',
     "*",
     "need = max_j yᵀb_j / s_jᵀ|y| makes every yᵀb'_j <= 0 by construction; the tests re-check B' independently (its exact level)"),
    ('synth/verify/tolerance.py', 'return Fraction(0)',
     ('0 -> 1',),
     "NOT proved equivalent: a reused mixture that fails a row would count as r = 1; no design tried (20 random 2 × 5 … 2 × 7, the tests' 8) reaches it, since the LPs' own mixtures certify every row at a feasible ε"),
    ('synth/analysis/tensions.py', 'return ok, _fl(max((r for r, _ in rows), default=Fraction(0)))',
     "*",
     'the default is used only for a matrix with no rows'),
    ('synth/analysis/capacity.py', 'if t_min == 0 or not alive:',
     "*",
     'with t_min = 0 the origin is in Z, so the inner radius is >= 0 and min(0, ·) = 0; with no column alive d = 0 gives 0: the same'),
    ('synth/analysis/capacity.py', 'if d == 0:',
     ('d == 0 -> d <= 0',),
     'd >= 0'),
    ('synth/analysis/capacity.py', 'if () not in asked:',
     ('() not in asked -> True',),
     '() evaluated twice: the same entry'),
    ('synth/analysis/capacity.py', 'rows &= (nz_all - nz[:, Fl].sum(axis=1)) > 0',
     ('nz_all - nz[:, Fl].sum(axis=1) > 0 -> nz_all - nz[:, Fl].sum(axis=1) != 0',),
     'a count of columns off the hyperplane is >= 0'),
    ('synth/analysis/capacity.py', 'per = {F: (0.0 if abs(r) <= RADIUS_ZERO * scale else r)',
     ('abs(r) <= RADIUS_ZERO * scale -> abs(r) < RADIUS_ZERO * scale',),
     'differs only at exact equality with the threshold'),
    ('synth/signs/chirotope.py', 'neg = (sides < 0).sum(axis=1)',
     ('sides < 0 -> sides != 0',),
     "NOT proved equivalent: the least + side over the hyperplanes equalled the least of min(+, −) on every "
     "matrix tried (the tests' and 4,000 random 3 × 7 / 3 × 8)"),
    ('synth/signs/chirotope.py', 'return HyperplaneCounts(sides, (pos + neg) > 0, pos, neg)',
     ('pos + neg > 0 -> pos + neg != 0',),
     'counts are >= 0'),
    ('synth/signs/chirotope.py', 'sets = _lex_sorted([k for k, s in zip(keys, sizes) if s == smallest], m)',
     ('s == smallest -> s <= smallest',),
     'smallest is the minimum: <= is =='),
    ('synth/signs/chirotope.py', 'covered[a:a + step] = ((g & K[None, :]) == K[None, :]).any(axis=1)',
     ('g & K[None, :] == K[None, :] -> g & K[None, :] <= K[None, :]', 'g & K[None, :] == K[None, :] -> g & K[None, :] >= K[None, :]'),
     'g & K <= K always (bits of K only): >= is =='),
    ('synth/signs/chirotope.py', 'if len(kept) > limit:',
     ('len(kept) > limit -> False',),
     "only stops early: the list is cut to the limit and 'complete' is len(kept) <= limit either way"),
    ('synth/signs/minors.py', 'if len(sets) and big < 2 ** 52:',
     "*",
     'the fast path needs H·threshold < 1/4, which integer entries >= 2^52 never meet, and every minor outside it goes to Bareiss: the answers are the same'),
    ('synth/signs/minors.py', 'fast = np.flatnonzero(had * sign_threshold(n) < 0.25)',
     "*",
     'the next line sends every minor outside the original fast set to Bareiss, overwriting the rounded float: a wider fast set changes nothing'),
    ('synth/signs/minors.py', 'todo = np.flatnonzero(~(had * sign_threshold(n) < 0.25))',
     ('had * sign_threshold(n) < 0.25 -> had * sign_threshold(n) <= 0.25', 'had * sign_threshold(n) < 0.25 -> had * sign_threshold(n) == 0.25'),
     'differs only at exact equality with 1/4 (then the fast set holds the minor; Bareiss gives the same integer)'),
    ('synth/signs/minors.py', 'sure = (np.abs(vals) > sign_threshold(n) * had)',
     ('np.abs(vals) > sign_threshold(n) * had -> np.abs(vals) >= sign_threshold(n) * had', 'np.abs(vals) > sign_threshold(n) * had -> np.abs(vals) == sign_threshold(n) * had'),
     'differs only at exact equality with the bound (== trusts nothing: all exact)'),
    ('synth/signs/minors.py', 'if len(unsure):',
     "*",
     'with nothing unsure the exact step is a no-op'),
    ('synth/pipeline/bound.py', 'if v.ok and level >= faults:',
     ('level >= faults -> level == faults',),
     'a level above faults at the first size with a pattern: not seen (it needs more tendons); would only drop that pattern'),
    ('synth/pipeline/bound.py', 'infeasible == m - 1',
     "*",
     'the sizes are tried in order and each earlier one is INFEASIBLE (else the loop returned): infeasible is m − 1 here'),
    ('synth/pipeline/bound.py', 'if tried >= max_patterns:',
     ('tried >= max_patterns -> tried == max_patterns',),
     'tried grows by 1 from 0'),
    ('synth/pipeline/bound.py', 'if m <= 9:',
     "*",
     "blocking the pattern's orbit or only the pattern itself are both sound (the pattern is blocked either way); the orbit saves retrying relabelled copies"),
    ('synth/distributed/split.py', 'calls, complete, stopped, foreign = 0, False, None, 0',
     ('0 -> -1', '0 -> 1'),
     'solver-call and foreign-pattern counts: statistics, no claim rests on them'),
    ('synth/distributed/classify.py', 'complete = len(p.prefixes) == sum(1 for v in found.values() if v[2])',
     ('len(p.prefixes) == sum((1 for v in found.values() if v[2])) -> len(p.prefixes) <= sum((1 for v in found.values() if v[2]))', 'len(p.prefixes) == sum((1 for v in found.values() if v[2])) -> len(p.prefixes) >= sum((1 for v in found.values() if v[2]))'),
     'the tasks finished are at most the prefixes: <= is =='),
    ('synth/atlas/check.py', 'if len(row.A) != n - 2 or len(row.abcd) != 4',
     ('len(row.A) != n - 2 -> len(row.A) < n - 2', 'len(row.A) != n - 2 -> len(row.A) > n - 2'),
     "a row with the wrong |A| names minors the pattern does not have: refused as 'no sign for minor'"),
    ('synth/atlas/check.py', 'or len(set(row.abcd)) < 4',
     ('len(set(row.abcd)) < 4 -> len(set(row.abcd)) != 4',),
     'abcd has 4 entries (checked first): a set of them has at most 4'),
    ('synth/models/mujoco.py', 'B[np.abs(B) <= MOMENT_ZERO * col] = 0.0',
     ('np.abs(B) <= MOMENT_ZERO * col -> np.abs(B) < MOMENT_ZERO * col',),
     'differs only at exact equality with the threshold'),
    ('synth/report/mjcf_export.py', 'if worst > EXPORT_RTOL or differ or lvl != level:',
     ('lvl != level -> lvl < level', 'lvl != level -> lvl > level'),
     'with the exact method the level is a function of the minor signs compared just before (differ): '
     'equal signs, equal levels; the clause decides only on the LP/MILP path'),
    ('synth/report/mjcf_export.py', 'if lvl != level:',
     ('lvl != level -> lvl < level', 'lvl != level -> lvl <= level', 'lvl != level -> lvl == level',
      'lvl != level -> lvl > level', 'lvl != level -> lvl >= level', 'lvl != level -> False', 'lvl != level -> True'),
     'only the wording of a refusal already decided on the line before (whether the levels are named)'),
    ('synth/report/mjcf_export.py', 'if k == 0 and precision == "undecided":',
     ('k == 0 -> k <= 0', 'k == 0 -> k >= 0', "precision == 'undecided' -> precision >= 'undecided'"),
     'k counts postures from 0 and precision is set at k = 0 only (an undecided one returns there); '
     "'undecided' sorts after 'exact' and 'short', the only other statuses"),
    ('synth/signs/minors.py', 'sure = (np.abs(vals) > sign_threshold(n) * had) & (had > 1e-290)',
     ('had > 1e-290 -> had >= 1e-290', 'had > 1e-290 -> had == 1e-290', '1e-290 -> 1e-287'),
     'trusts fewer float signs (or none): the rest are decided exactly, the same signs'),
    ('synth/signs/chirotope.py', 'new = [k for k in group if not any(t & k == t for t in kept)]',
     ('t & k == t -> t & k >= t', 't & k == t -> t & k <= t'),
     't & k <= t always: >= is =='),
    ('synth/atlas/check.py', 'if len(row.A) != n - 2 or len(row.abcd) != 4',
     ('len(row.abcd) != 4 -> len(row.abcd) < 4', 'len(row.abcd) != 4 -> len(row.abcd) > 4'),
     'three indices have fewer than 4 distinct ones (refused next); five fail to unpack: an error, never an '
     'accepted certificate'),
    ('synth/atlas/check.py', 'if len(row.A) != n - 2 or len(row.abcd) != 4',
     ('sorted(row.abcd) != list(row.abcd) -> sorted(row.abcd) < list(row.abcd)',
      'sorted(row.abcd) != list(row.abcd) -> sorted(row.abcd) > list(row.abcd)'),
     'the sorted order is a normal form, not a soundness condition: the term signs are recomputed with their '
     'own sorting signs, so a row with its indices in another order is still a valid inequality'),
    ('synth/verify/tolerance.py', 'return Fraction(0)', ('0 -> -1',),
     'a failed row gives r <= 0 either way, and lo only ever rises (r > lo)'),
    ('synth/analysis/lp.py', 'if not ok:', ('not ok -> True',),
     'NOT proved equivalent: in the LP climb without a MILP answer this stops at the first set of each size; the '
     'lower side (every set of size |F| - 1, repeated) still reaches the smallest fatal size, unless there are '
     'more than lower_limit such sets (then the report says the lower bound rests on the MILP)'),
    ('synth/atlas/check.py', 'or not {row.big, row.small} <= {0, 1, 2}',
     ('{row.big, row.small} <= {0, 1, 2} -> {row.big, row.small} < {0, 1, 2}',),
     'big != small (checked before): a 2-set inside {0, 1, 2} is a proper subset'),
    ('synth/atlas/check.py', 'if not (others[0] == others[1] == -t[row.big]):',
     ('others[0] == others[1] == -t[row.big] -> others[0] == others[1] <= -t[row.big]',
      'others[0] == others[1] == -t[row.big] -> others[0] == others[1] >= -t[row.big]'),
     'accepts in addition only rows of a relation whose three terms have one sign, which no real matrix has '
     'either (a Grassmann-Plücker violation)'),
    ('synth/atlas/check.py', 'if all(v > 0 for v in t) or all(v < 0 for v in t):',
     ('v > 0 -> v >= 0', '0 -> -1', 'v < 0 -> v <= 0', '0 -> 1'),
     'the terms are +1 or -1: these tests are the same'),
    ('synth/atlas/decide.py', 'if fp is not None:', ('fp is not None -> True',),
     'with no final polynomial the check fails on None: an error, never a certificate'),
)


def note_for(x: "Mutant") -> str | None:
    """Why the surviving mutant ``x`` cannot change a claim (:data:`EQUIVALENT`), or None."""
    for module, text, muts, why in EQUIVALENT:
        if x.module == module and text in x.text and (muts == "*" or f"{x.before} -> {x.after}" in muts):
            return why
    return None


# ---------------------------------------------------------------------------- generation
@dataclass(frozen=True)
class Mutant:
    module: str
    function: str
    line: int            # 1-based, in the module as read
    before: str          # the node's source, as unparsed
    after: str
    kind: str
    start: int           # byte offsets of the node in the module's source
    end: int
    text: str = ""       # the source line (stripped) the node starts on

    @property
    def key(self) -> str:
        """Stable across line shifts: module, function, the line's text and the change."""
        return f"{self.module}::{self.function}: `{self.text}`: {self.before} -> {self.after}"

    def apply(self, src: bytes) -> bytes:
        return src[:self.start] + b"(" + self.after.encode() + b")" + src[self.end:]


_CMP = (ast.Lt, ast.LtE, ast.Gt, ast.GtE, ast.Eq, ast.NotEq)
_PAIRS = {ast.Is: ast.IsNot, ast.IsNot: ast.Is, ast.In: ast.NotIn, ast.NotIn: ast.In}
_BOOLISH_CALLS = {"all", "any", "bool", "isinstance"}


def _boolish(e: ast.AST) -> bool:
    return (isinstance(e, (ast.Compare, ast.BoolOp)) or (isinstance(e, ast.UnaryOp) and isinstance(e.op, ast.Not))
            or (isinstance(e, ast.Call) and isinstance(e.func, ast.Name) and e.func.id in _BOOLISH_CALLS))


def _plus(e: ast.AST, d: int) -> ast.AST:
    return ast.BinOp(left=copy.deepcopy(e), op=ast.Add() if d > 0 else ast.Sub(), right=ast.Constant(1))


def _node_mutations(node: ast.AST):
    """(kind, replacement node) for one node."""
    if isinstance(node, ast.Compare):
        for i, op in enumerate(node.ops):
            alts = [c for c in _CMP if not isinstance(op, c)] if isinstance(op, _CMP) else \
                [_PAIRS[type(op)]] if type(op) in _PAIRS else []
            for alt in alts:
                new = copy.deepcopy(node)
                new.ops[i] = alt()
                yield "compare", new
    elif isinstance(node, ast.BoolOp):
        new = copy.deepcopy(node)
        new.op = ast.Or() if isinstance(node.op, ast.And) else ast.And()
        yield "and/or", new
    elif isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.Not, ast.USub)) \
            and not isinstance(node.operand, ast.Constant):
        yield "negation", copy.deepcopy(node.operand)
    elif isinstance(node, ast.Constant):
        v = node.value
        if isinstance(v, bool):
            yield "bool", ast.Constant(not v)
        elif isinstance(v, int):
            yield "off-by-one", ast.Constant(v + 1)
            yield "off-by-one", ast.Constant(v - 1)
        elif isinstance(v, float) and 0 < abs(v) < 1:
            yield "tolerance", ast.Constant(float(Decimal(repr(v)) * 1000))     # 1e-09 -> 1e-06
    elif isinstance(node, ast.Name) and (node.id in TOLERANCE_NAMES or node.id.endswith("_TOL")) \
            and isinstance(node.ctx, ast.Load):
        yield "tolerance", ast.BinOp(left=ast.Name(node.id, ast.Load()), op=ast.Mult(), right=ast.Constant(1000))
    elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "range" \
            and node.args and not isinstance(node.args[-1], ast.Constant):
        for d in (1, -1):
            new = copy.deepcopy(node)
            new.args[-1] = _plus(node.args[-1], d)
            yield "off-by-one", new
    elif isinstance(node, ast.Attribute) and node.attr in ATTRIBUTE_SWAPS:
        new = copy.deepcopy(node)
        new.attr = ATTRIBUTE_SWAPS[node.attr]
        yield "attribute", new
    elif isinstance(node, ast.Subscript) and isinstance(node.slice, ast.Slice):
        for part in ("lower", "upper"):
            b = getattr(node.slice, part)
            if b is not None and not isinstance(b, ast.Constant):
                for d in (1, -1):
                    new = copy.deepcopy(node)
                    setattr(new.slice, part, _plus(b, d))
                    yield "off-by-one", new


def _statement_mutations(node: ast.AST):
    """(kind, target node, replacement): a guard's condition forced (the check ignored, or always
    taken); a returned boolean (or the first item of a returned tuple) forced; a conditional
    return reduced to one of its branches."""
    if isinstance(node, (ast.If, ast.While)) and not isinstance(node.test, ast.Constant):
        for b in (True, False):
            yield "condition", node.test, ast.Constant(b)
    if not isinstance(node, ast.Return) or node.value is None:
        return
    v = node.value
    if isinstance(v, ast.IfExp):
        yield "return", v, copy.deepcopy(v.body)
        yield "return", v, copy.deepcopy(v.orelse)
    if isinstance(v, ast.Tuple) and v.elts and _boolish(v.elts[0]):
        for b in (True, False):
            yield "return", v.elts[0], ast.Constant(b)
    elif _boolish(v):
        for b in (True, False):
            yield "return", v, ast.Constant(b)


def _functions(tree: ast.Module):
    """(dotted name, node) of every function and method, nested ones included."""
    out = []

    def walk(node, prefix):
        for ch in ast.iter_child_nodes(node):
            if isinstance(ch, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                name = f"{prefix}{ch.name}"
                if not isinstance(ch, ast.ClassDef):
                    out.append((name, ch))
                walk(ch, name + ".")
            else:
                walk(ch, prefix)
    walk(tree, "")
    return out


def _inside_fstring(tree: ast.AST) -> set[int]:
    ids = set()
    for n in ast.walk(tree):
        if isinstance(n, ast.JoinedStr):
            ids.update(id(x) for x in ast.walk(n))
    return ids


def guard_lines(src: str, guard: Guard, tree: ast.Module | None = None) -> set[int]:
    """The 1-based line numbers a guard covers (empty if its function is not found)."""
    tree = tree or ast.parse(src)
    text = src.splitlines()
    if guard.function == "*":
        span = set(range(1, len(text) + 1))
    elif guard.function == "<module>":
        span = set()
        for st in tree.body:
            if not isinstance(st, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                span.update(range(st.lineno, st.end_lineno + 1))
    else:
        fns = dict(_functions(tree))
        if guard.function not in fns:
            return set()
        f = fns[guard.function]
        body = f.body
        if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                and isinstance(body[0].value.value, str):
            body = body[1:]                      # not the docstring
        if not body:
            return set()
        span = set(range(body[0].lineno, f.end_lineno + 1))
        # nested functions are guards of their own
        for name, g in _functions(tree):
            if g is not f and name.startswith(guard.function + ".") and guard.function != "<module>":
                span -= set(range(g.lineno, g.end_lineno + 1))
    if guard.lines:
        span = {i for i in span if any(s in text[i - 1] for s in guard.lines)}
    return span


def mutants(src: str, module: str, guards) -> list[Mutant]:
    """Every mutant of the guard lines of ``src`` (deduplicated by the source it makes)."""
    tree = ast.parse(src)
    raw = src.encode()
    starts = [0]
    for line in raw.splitlines(keepends=True):
        starts.append(starts[-1] + len(line))
    fstr = _inside_fstring(tree)

    def off(line: int, col: int) -> int:
        return starts[line - 1] + col

    out, seen = [], set()
    for g in guards:
        lines = guard_lines(src, g, tree)
        if not lines:
            raise SystemExit(f"mutate_guards: {module}: no guard lines for {g.function} {g.lines} "
                             "(renamed? update GUARDS)")
        for node in ast.walk(tree):
            if getattr(node, "lineno", None) not in lines:
                continue
            if isinstance(node, ast.Constant) and isinstance(node.value, str):
                continue
            if id(node) in fstr and not isinstance(node, ast.Attribute):
                continue
            muts = [(k, node, new) for k, new in _node_mutations(node)] + list(_statement_mutations(node))
            for kind, target, new in muts:
                a, b = off(target.lineno, target.col_offset), off(target.end_lineno, target.end_col_offset)
                before = ast.unparse(target)
                after = ast.unparse(new)
                if before == after:
                    continue
                try:                 # the byte range must hold exactly the node (f-string positions)
                    seg = ast.parse(raw[a:b].decode().strip(), mode="eval").body
                except (SyntaxError, UnicodeDecodeError):
                    continue
                if ast.dump(seg) != ast.dump(target, include_attributes=False):
                    continue
                m = Mutant(module, g.function, target.lineno, before, after, kind, a, b,
                           src.splitlines()[target.lineno - 1].strip())
                try:
                    mutated = m.apply(raw)
                    ast.parse(mutated)
                except SyntaxError:
                    continue
                if mutated in seen:
                    continue
                seen.add(mutated)
                out.append(m)
    return sorted(out, key=lambda m: (m.line, m.start, m.kind, m.after))


# ---------------------------------------------------------------------------- running
def _copy_tree(dest: Path) -> None:
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".ipynb_checkpoints")
    for name in ("synth", "tests", "problems"):
        shutil.copytree(ROOT / name, dest / name, ignore=ignore)
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, dest / name)


def _pytest_args(spec: str) -> list[str]:
    if "::-k " in spec:
        f, k = spec.split("::-k ", 1)
        return [f, "-k", k]
    return [spec]


_PRELOAD = ("numpy", "scipy.optimize", "scipy.linalg", "pytest", "hypothesis", "hypothesis.strategies",
            "pysat.solvers", "pysat.card", "mujoco")


def preload() -> None:
    """Import the third-party packages once in this process: every test run is a fork of it, so
    it only imports ``synth`` (from the copy) and runs the tests. Nothing of ``synth`` is imported."""
    import importlib
    for name in _PRELOAD:
        try:
            importlib.import_module(name)
        except ImportError:
            pass
    assert not any(k == "synth" or k.startswith("synth.") for k in sys.modules), "synth imported before the fork"


def _child(work: Path, tests) -> int:
    os.chdir(work)
    sys.path[:0] = [str(work)]
    os.environ.update(PYTHONPATH=str(work), PYTHONDONTWRITEBYTECODE="1")
    sys.dont_write_bytecode = True
    import pytest
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    for spec in tests:
        code = pytest.main(["-x", "-q", "-p", "no:cacheprovider", *_pytest_args(spec)])
        if code != 0:
            return int(code)
    return 0


def _start(work: Path, tests) -> int:
    """Fork a child that runs ``tests`` in ``work`` (its own process group); its pid."""
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:
        code = 3
        try:
            os.setsid()
            code = _child(work, tests)
        except BaseException:
            code = 3
        finally:
            os._exit(code)
    return pid


def _kill(pid: int) -> None:
    try:
        os.killpg(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    try:
        os.waitpid(pid, 0)
    except ChildProcessError:
        pass


def _outcome(status: int, tests) -> str:
    code = os.waitstatus_to_exitcode(status)
    if code == 5:                                # no tests collected: a broken selection, not a kill
        raise SystemExit(f"mutate_guards: {tests} selects no tests")
    return "passed" if code == 0 else "failed"


def _run(work: Path, tests, timeout: float) -> tuple[str, float]:
    """'passed', 'failed' or 'timeout' for the tests in ``work`` (a forked child), and the seconds taken."""
    t0 = time.monotonic()
    pid = _start(work, tests)
    try:
        while True:
            got, status = os.waitpid(pid, os.WNOHANG)
            if got:
                return _outcome(status, tests), time.monotonic() - t0
            if time.monotonic() - t0 > timeout:
                _kill(pid)
                return "timeout", time.monotonic() - t0
            time.sleep(0.02)
    except BaseException:                       # Ctrl-C / SIGTERM: the child goes too
        _kill(pid)
        raise


def run_mutants(plan, works: list[Path], deadline: float, progress=None) -> tuple[list, list]:
    """Every mutant of ``plan`` [(Module, [Mutant])], ``len(works)`` at a time (one copy of the
    package each). Returns the table rows and the survivors; what the deadline or an interrupt
    leaves is counted as not run."""
    counts = {m.path: {"killed": 0, "survived": 0, "timeout": 0, "not run": 0} for m, _ in plan}
    queue, timeouts = [], {}
    for m, ms in plan:                          # the unmutated tests must pass first
        if not ms:
            continue
        status, base = _run(works[0], m.tests, 600.0)
        if status != "passed":
            print(f"mutate_guards: the tests of {m.path} fail without a mutant ({', '.join(m.tests)}): "
                  "its mutants are not run", file=sys.stderr)
            counts[m.path]["not run"] = len(ms)
            continue
        timeouts[m.path] = 3 * base + 15
        queue += [(m, x) for x in ms]
    total, done, survivors = len(queue), 0, []
    running: dict[int, tuple] = {}               # pid -> (work, module, mutant, original, t0)
    free = list(works)
    try:
        while queue or running:
            while queue and free and time.monotonic() < deadline:
                m, x = queue.pop(0)
                w = free.pop()
                target = w / m.path
                original = target.read_bytes()
                target.write_bytes(x.apply(original))
                running[_start(w, m.tests)] = (w, m, x, original, time.monotonic())
            if not running:
                break
            time.sleep(0.02)
            for pid, (w, m, x, original, t0) in list(running.items()):
                got, status = os.waitpid(pid, os.WNOHANG)
                if got:
                    res = {"failed": "killed", "passed": "survived"}[_outcome(status, m.tests)]
                elif time.monotonic() - t0 > timeouts[m.path]:
                    _kill(pid)
                    res = "timeout"
                else:
                    continue
                del running[pid]
                (w / m.path).write_bytes(original)
                free.append(w)
                done += 1
                counts[m.path][res] += 1
                if res == "survived":
                    survivors.append(x)
                if progress:
                    progress(f"[{done}/{total}] {m.path}:{x.line} {x.before} -> {x.after}: {res}")
    except KeyboardInterrupt:
        print("mutate_guards: interrupted; the rest is not run", file=sys.stderr)
    finally:
        for pid, (w, m, x, original, t0) in running.items():
            _kill(pid)
            (w / m.path).write_bytes(original)
    for m, x in queue:
        counts[m.path]["not run"] += 1          # left by the deadline or an interrupt
    for pid, (w, m, x, original, t0) in running.items():
        counts[m.path]["not run"] += 1
    rows = [(m.path, len(ms), counts[m.path]) for m, ms in plan]
    return rows, survivors


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def _cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--module", action="append", help="only modules whose path contains this (repeatable)")
    ap.add_argument("--list", action="store_true", help="print the mutants, do not run them")
    ap.add_argument("--time-limit", type=float, default=1800.0,
                    help="seconds in all (default 1800); the modules not reached are reported as not run")
    ap.add_argument("--max-mutants", type=int, default=2000, help="refuse a run of more mutants than this")
    ap.add_argument("--jobs", type=int, default=2, help="mutants run at a time (default 2; one package copy each)")
    args = ap.parse_args(argv)
    if not 1 <= args.jobs <= 16:
        ap.error(f"--jobs: expected 1 to 16, got {args.jobs}")
    if args.time_limit <= 0:
        ap.error(f"--time-limit: expected a positive number of seconds, got {args.time_limit:g}")
    mods = [m for m in GUARDS if not args.module or any(s in m.path for s in args.module)]
    if not mods:
        ap.error(f"--module: no module matches {args.module}; modules: {', '.join(m.path for m in GUARDS)}")
    plan = [(m, mutants((ROOT / m.path).read_text(), m.path, m.guards)) for m in mods]
    total = sum(len(ms) for _, ms in plan)
    if args.list:
        for m, ms in plan:
            for x in ms:
                print(f"{m.path}:{x.line}  [{x.kind}]  {x.function}: {x.before}  ->  {x.after}")
        print(f"{total} mutants")
        return 0
    if total > args.max_mutants:
        ap.error(f"{total} mutants, more than --max-mutants {args.max_mutants}; select with --module")
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    signal.signal(signal.SIGTERM, _interrupt)
    preload()
    t0, cpu0 = time.monotonic(), _cpu()
    deadline = t0 + args.time_limit
    with tempfile.TemporaryDirectory(prefix="mutate_guards_") as tmp:
        works = []
        for i in range(args.jobs):
            works.append(Path(tmp) / f"w{i}")
            _copy_tree(works[-1])
        rows, survivors = run_mutants(plan, works, deadline,
                                      progress=lambda line: print(line, file=sys.stderr, flush=True))
    done = sum(c["killed"] + c["survived"] + c["timeout"] for _, _, c in rows)
    wall, cpu = time.monotonic() - t0, _cpu() - cpu0
    print(table(rows))
    print(f"\n{done} mutants run in {wall:.0f} s ({cpu:.0f} CPU-seconds)")
    if survivors:
        print("\nsurvivors:")
        for x in survivors:
            note = note_for(x)
            print(f"  {x.module}:{x.line} {x.function}: {x.before} -> {x.after}")
            if note is None:
                print("      NEW: no test kills it and no note says why")
            elif note.startswith("NOT proved"):
                print(f"      known: {note}")
            else:
                print(f"      equivalent: {note}")
            if not note:
                print(f"      key: {x.key!r}")
    new = [x for x in survivors if note_for(x) is None]
    return 1 if new else 0


def table(rows) -> str:
    head = f"{'module':34} {'mutants':>7} {'killed':>7} {'timeout':>7} {'survived':>8} {'not run':>7} {'score':>6}"
    out = [head, "-" * len(head)]
    tot = {"killed": 0, "survived": 0, "timeout": 0, "not run": 0}
    n_all = 0
    for path, n, c in rows:
        for k in tot:
            tot[k] += c[k]
        n_all += n
        out.append(_row(path, n, c))
    out.append("-" * len(head))
    out.append(_row("all", n_all, tot))
    return "\n".join(out)


def _row(path, n, c) -> str:
    run = c["killed"] + c["timeout"] + c["survived"]
    score = f"{100 * (c['killed'] + c['timeout']) / run:.1f}%" if run else "—"
    return (f"{path:34} {n:7d} {c['killed']:7d} {c['timeout']:7d} {c['survived']:8d} {c['not run']:7d} "
            f"{score:>6}")


if __name__ == "__main__":
    sys.exit(main())
