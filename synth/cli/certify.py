"""``synth certify FILE…``: re-check realisability certificates from scratch.

Reads the files ``synth patterns --realise --certificates DIR`` writes (or a
directory of them) and checks each one with nothing but exact arithmetic and
the file: this module imports no code of :mod:`synth.atlas` (nor of the sign
layer that produced the answer), so a bug there cannot vouch for itself.

For every file:

* the pattern gives every n×n minor a sign ±1 and is ``faults``-fault
  tolerant: every hyperplane spanned by n−1 tendons has at least faults+1
  tendons strictly on each side (side of e = sign of det[columns S…, e]);
* ``"realisation": "matrix"``: the exact matrix has every minor's sign
  (fraction-free integer determinants) equal to the pattern's;
* ``"realisation": "certificate"``, kind ``biquadratic final polynomial``:
  for each row the named big term of its Grassmann–Plücker relation has the
  sign opposite to the other two (so |big| = |small| + |third| > |small|), the
  weights are positive integers, and the weighted rows
  log|big| − log|small| cancel to the zero vector: they would add up to 0 > 0;
* kind ``grassmann-plucker``: the three terms have one sign, so they cannot sum to 0.

Exit status 0 when every file checks, 1 when some check fails, 2 for a file
that cannot be read as a certificate.
"""
from __future__ import annotations

import json
import os
import stat
import sys
from dataclasses import dataclass
from fractions import Fraction
from itertools import combinations
from math import comb, gcd
from pathlib import Path

from synth.errors import InputError

FORMAT = "synth-realisability-certificate"
TERMS = {"ab|cd": 0, "ac|bd": 1, "ad|bc": 2}


@dataclass(frozen=True)
class CertifyResult:
    """Outcome for one file: ``ok``, the claim, what was checked or what failed."""

    path: str
    ok: bool
    claim: str
    checked: tuple[str, ...] = ()
    problems: tuple[str, ...] = ()

    def to_json(self) -> dict:
        return {"file": self.path, "ok": self.ok, "claim": self.claim, "checked": list(self.checked),
                "problems": list(self.problems)}


# ------------------------------------------------------------ exact arithmetic (own code)
def _det(M: list[list[int]]) -> int:
    """Fraction-free (Bareiss) determinant of a square integer matrix."""
    n = len(M)
    A = [list(r) for r in M]
    sign, prev = 1, 1
    for k in range(n - 1):
        if A[k][k] == 0:
            for i in range(k + 1, n):
                if A[i][k] != 0:
                    A[k], A[i] = A[i], A[k]
                    sign = -sign
                    break
            else:
                return 0
        for i in range(k + 1, n):
            for j in range(k + 1, n):
                A[i][j] = (A[i][j] * A[k][k] - A[i][k] * A[k][j]) // prev
        prev = A[k][k]
    return sign * A[n - 1][n - 1] if n else 1


def _perm_sign(seq) -> int:
    s = list(seq)
    if len(set(s)) < len(s):
        return 0
    inv = sum(1 for i in range(len(s)) for j in range(i + 1, len(s)) if s[i] > s[j])
    return -1 if inv % 2 else 1


def _bracket(chi: dict, cols) -> int:
    """Sign of det[b_c for c in cols] (in that order) under the pattern χ."""
    return _perm_sign(cols) * chi[tuple(sorted(cols))]


def _terms(chi: dict, A, abcd) -> list[int]:
    a, b, c, d = abcd
    A = tuple(A)
    return [_bracket(chi, A + (a, b)) * _bracket(chi, A + (c, d)),
            -_bracket(chi, A + (a, c)) * _bracket(chi, A + (b, d)),
            _bracket(chi, A + (a, d)) * _bracket(chi, A + (b, c))]


def _pairs(A, abcd, k):
    a, b, c, d = abcd
    (x, y), (z, w) = (((a, b), (c, d)), ((a, c), (b, d)), ((a, d), (b, c)))[k]
    return tuple(sorted(tuple(A) + (x, y))), tuple(sorted(tuple(A) + (z, w)))


# ------------------------------------------------------------ reading
def _label(text: str, m: int) -> tuple[int, ...]:
    t = str(text).strip().upper().removeprefix("D")
    parts = t.replace(",", " ").split() if ("," in t or " " in t) else (list(t) if m < 10 else None)
    if parts is None:
        raise ValueError(f"minor label {text!r}: separate tendon numbers by commas when there are 10 or more")
    return tuple(int(p) - 1 for p in parts)


#: A certificate file is a few kilobytes; anything far larger is not one (and is never read whole).
MAX_CERTIFICATE_BYTES = 64 * 1024 * 1024

#: Longest number text and largest decimal exponent of a matrix entry: a design file's limits
#: (``synth.signs.exact.MAX_NUMBER_CHARS``, ``MAX_EXPONENT``, repeated here so that this module imports
#: nothing of the sign layer; a test checks that they agree). ``Fraction("1e100000000")`` would
#: build a hundred-million-digit integer.
MAX_NUMBER_CHARS, MAX_EXPONENT = 1000, 1000

#: Minors a certificate's pattern may have: the command line's size guard of a sign search
#: (``synth.cli.common.MAX_MINORS``; the atlas writes at most C(9, 4) = 126).
MAX_CERTIFICATE_MINORS = 20_000


def _number(x) -> Fraction:
    """A matrix entry (a string like "3/2" or "-1.5e3", or a JSON number) read exactly, with the
    length and exponent guard of a design file: ValueError for anything else."""
    if isinstance(x, bool) or not isinstance(x, (str, int, float)):
        raise ValueError("not a number")
    t = str(x).strip()
    if len(t) > MAX_NUMBER_CHARS:
        raise ValueError(f"a number of {len(t):,} characters (at most {MAX_NUMBER_CHARS})")
    mant, e, exp = t.lower().partition("e")
    if e:
        digits = exp.lstrip("+-")
        if not (digits.isascii() and digits.isdigit()) or int(digits) > MAX_EXPONENT:
            raise ValueError(f"exponent {exp[:20]} out of range (at most ±{MAX_EXPONENT})")
    return Fraction(t)


def _minors_at_most(m: int, n: int, cap: int) -> int | None:
    """C(m, n) if it is at most ``cap``, else None (computed without building a huge number)."""
    if not 0 <= n <= m:
        return 0
    k = min(n, m - n)
    c = 1
    for i in range(k):
        c = c * (m - i) // (i + 1)
        if c > cap:
            return None
    return c


def _read(path: Path) -> dict:
    try:
        st = os.stat(path)
        if not stat.S_ISREG(st.st_mode):
            raise InputError(f"{path}: not a regular file; give a certificate file (class-NNNNN.json) or its folder")
        with open(path, "rb") as f:
            raw = f.read(MAX_CERTIFICATE_BYTES + 1)
        if len(raw) > MAX_CERTIFICATE_BYTES:
            raise InputError(f"{path}: more than {MAX_CERTIFICATE_BYTES:,} bytes; not a certificate file")
        data = json.loads(raw.decode("utf-8"))
    except OSError as e:
        raise InputError(f"{path}: cannot read the certificate file ({e.strerror})") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise InputError(f"{path}: not a JSON certificate file ({e})") from None
    except InputError:
        raise
    except ValueError:           # an integer of more digits than Python converts (4,300)
        raise InputError(f"{path}: not a certificate file (a number of more than "
                         f"{sys.get_int_max_str_digits():,} digits)") from None
    except RecursionError:       # "[[[[…" nested deeper than the parser goes
        raise InputError(f"{path}: not a certificate file (JSON nested too deeply)") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise InputError(f"{path}: not a synth realisability certificate (\"format\" must be \"{FORMAT}\"; "
                         "atlas.json is the index, name the class-NNNNN.json files)")
    return data


def _int(data, key, lo, path) -> int:
    v = data.get(key)
    if type(v) is not int or v < lo:
        raise InputError(f"{path}: \"{key}\" must be a whole number >= {lo}, got {v!r}")
    return v


def check_certificate(data: dict, path: str = "certificate") -> CertifyResult:
    """Check one certificate object (the parsed JSON of a class file) from scratch."""
    n = _int(data, "dof", 1, path)
    m = _int(data, "tendons", n, path)
    f = _int(data, "faults", 0, path)
    minors = _minors_at_most(m, n, MAX_CERTIFICATE_MINORS)
    if minors is None:
        raise InputError(f"{path}: dof = {n}, tendons = {m}: more than {MAX_CERTIFICATE_MINORS:,} minors; not a "
                         f"certificate synth writes (the atlas has at most 9 tendons)")
    if f > m - n:
        raise InputError(f"{path}: faults = {f} is impossible with {m} tendons and {n} joints (at most m-n = "
                         f"{m - n} tendons can be lost)")
    kind = data.get("realisation")
    problems: list[str] = []
    checked: list[str] = []
    raw = data.get("pattern")
    if not isinstance(raw, dict):
        raise InputError(f"{path}: \"pattern\" must map minor labels to +1 or -1")
    chi: dict[tuple[int, ...], int] = {}
    for k, v in raw.items():
        try:
            S = _label(k, m)
        except ValueError as e:
            raise InputError(f"{path}: {e}") from None
        if list(S) != sorted(set(S)) or len(S) != n or any(i < 0 or i >= m for i in S):
            raise InputError(f"{path}: minor label {k!r} is not {n} distinct increasing tendons in 1..{m}")
        if v not in (1, -1) or type(v) is not int:
            raise InputError(f"{path}: the sign of D{k} must be 1 or -1, got {v!r}")
        chi[S] = v
    if len(chi) != minors:
        problems.append(f"the pattern gives {len(chi)} of the {minors} minors; all are needed")
        return CertifyResult(path, False, str(kind), (), tuple(problems))
    claim = {"matrix": "realisable", "certificate": "not realisable"}.get(kind)
    if claim is None:
        raise InputError(f"{path}: \"realisation\" must be \"matrix\" or \"certificate\", got {kind!r}")
    # fault tolerance of the pattern: every hyperplane has >= f+1 tendons strictly on each side
    worst = None
    for S in combinations(range(m), n - 1):
        sides = [_bracket(chi, S + (e,)) for e in range(m) if e not in S]
        k = min(sides.count(1), sides.count(-1))
        worst = k if worst is None else min(worst, k)
    level = worst - 1
    if level < f:
        problems.append(f"the pattern is {level}-fault tolerant, not {f} as the file claims")
    else:
        checked.append(f"pattern: {minors} minor signs, every hyperplane has >= {f + 1} tendons on each side "
                       f"({f}-fault tolerant)")
    if kind == "matrix":
        M = data.get("matrix")
        try:
            if not isinstance(M, list) or len(M) != n or any(not isinstance(r, list) or len(r) != m for r in M):
                raise TypeError
            rows = [[_number(x) for x in r] for r in M]
        except ValueError as e:
            raise InputError(f"{path}: \"matrix\": an entry is not an exact number ({e}); entries are strings "
                             f"like \"3/2\"") from None
        except (TypeError, ZeroDivisionError):
            raise InputError(f"{path}: \"matrix\" must be {n} rows of {m} exact numbers (strings like \"3/2\")") \
                from None
        if len(rows) != n or any(len(r) != m for r in rows):
            raise InputError(f"{path}: \"matrix\" must be {n} rows of {m} numbers")
        ints = []
        for r in rows:          # positive row scales keep every minor's sign
            d = 1
            for q in r:
                d = d * q.denominator // gcd(d, q.denominator)
            ints.append([int(q * d) for q in r])
        def sign(v):
            return (v > 0) - (v < 0)
        bad = [S for S in combinations(range(m), n)
               if sign(_det([[ints[i][j] for j in S] for i in range(n)])) != chi[S]]
        if bad:
            problems.append(f"{len(bad)} minor(s) of the matrix differ from the pattern, first "
                            f"D{''.join(str(i + 1) for i in bad[0]) if m < 10 else ','.join(str(i + 1) for i in bad[0])}")
        else:
            checked.append(f"matrix: all {minors} minors have the pattern's signs (exact integer determinants)")
    else:
        cert = data.get("certificate")
        if not isinstance(cert, dict):
            raise InputError(f"{path}: \"certificate\" must be an object with a \"kind\"")
        ck = cert.get("kind")
        if ck == "grassmann-plucker":
            A, abcd = _tendons(cert.get("A"), m, path), _tendons(cert.get("abcd"), m, path)
            if len(A) != n - 2 or len(abcd) != 4 or len(set(A) | set(abcd)) != n + 2:
                problems.append("the relation needs n-2 tendons A and 4 other distinct tendons a<b<c<d")
            else:
                t = _terms(chi, A, abcd)
                if all(x > 0 for x in t) or all(x < 0 for x in t):
                    checked.append("a three-term Grassmann–Plücker relation has three terms of one sign")
                else:
                    problems.append("the named relation's terms do not have one sign")
        elif ck == "biquadratic final polynomial":
            rows = cert.get("rows")
            if not isinstance(rows, list) or not rows:
                problems.append("the final polynomial has no rows")
            else:
                total: dict = {}
                for i, r in enumerate(rows, 1):
                    if not isinstance(r, dict):
                        raise InputError(f"{path}: row {i} of the certificate is not an object")
                    A, abcd = _tendons(r.get("A"), m, path), _tendons(r.get("abcd"), m, path)
                    w, big, small = r.get("weight"), TERMS.get(r.get("big")), TERMS.get(r.get("small"))
                    if len(A) != n - 2 or len(abcd) != 4 or list(abcd) != sorted(abcd) \
                            or len(set(A) | set(abcd)) != n + 2 or big is None or small is None or big == small:
                        problems.append(f"row {i} is malformed (A, a<b<c<d, big/small among ab|cd, ac|bd, ad|bc)")
                        break
                    if type(w) is not int or w <= 0:
                        problems.append(f"row {i}: weight {w!r} is not a positive integer")
                        break
                    t = _terms(chi, A, abcd)
                    if not all(t[k] == -t[big] for k in range(3) if k != big):
                        problems.append(f"row {i}: the term {r['big']} does not have the sign opposite to the "
                                        f"other two, so |{r['big']}| > |{r['small']}| does not follow")
                        break
                    for S, c in zip(_pairs(A, abcd, big) + _pairs(A, abcd, small), (w, w, -w, -w)):
                        total[S] = total.get(S, 0) + c
                else:
                    left = [S for S, v in total.items() if v]
                    if left:
                        problems.append(f"the weighted inequalities do not cancel: {len(left)} minor(s) remain")
                    else:
                        checked.append(f"final polynomial: {len(rows)} inequalities log|big| > log|small|, with "
                                       "positive integer weights, add up to 0 > 0")
        else:
            raise InputError(f"{path}: certificate kind must be \"biquadratic final polynomial\" or "
                             f"\"grassmann-plucker\", got {ck!r}")
    return CertifyResult(path, not problems, claim, tuple(checked), tuple(problems))


def _tendons(v, m, path) -> tuple[int, ...]:
    if not isinstance(v, list) or any(type(x) is not int or not 1 <= x <= m for x in v):
        raise InputError(f"{path}: tendon lists in the certificate must be numbers in 1..{m}, got {v!r}")
    return tuple(x - 1 for x in v)


def certify_paths(paths) -> list[CertifyResult]:
    """Check every file named (a directory: its class-*.json files, in order)."""
    files: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            got = sorted(p.glob("class-*.json"))
            if not got:
                raise InputError(f"{p}: no class-*.json certificate files in this directory")
            files += got
        elif p.exists():
            files.append(p)
        else:
            raise InputError(f"{p}: no such file")
    return [check_certificate(_read(f), str(f)) for f in files]


def register(sub) -> None:
    p = sub.add_parser("certify", help="re-check realisability certificates (files of synth patterns --realise)",
                       description="Re-check, from scratch and in exact arithmetic, each class file written by "
                                   "'synth patterns ... --realise --certificates DIR': a realising matrix or a "
                                   "proof that no matrix has the pattern's signs.")
    p.add_argument("files", nargs="+", metavar="FILE", help="class-NNNNN.json files, or directories of them")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    res = certify_paths(args.files)
    bad = [r for r in res if not r.ok]
    if args.json:
        from synth.cli.common import print_json
        print_json({"ok": not bad, "files": len(res), "failed": len(bad), "results": [r.to_json() for r in res]})
    else:
        for r in res if len(res) <= 20 else bad:
            mark = "OK" if r.ok else "FAILED"
            print(f"{r.path}: {mark} — {r.claim}")
            for line in (r.checked if r.ok else r.problems):
                print(f"  {line}")
        print(f"{len(res) - len(bad)} of {len(res)} certificate file(s) check"
              + ("" if not bad else f"; {len(bad)} FAILED"))
    return 1 if bad else 0
