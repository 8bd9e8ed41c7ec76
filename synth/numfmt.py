"""Printed numbers that back a claim, rounded towards safety.

A report line such as "capacity 0.5547" promises at least that much torque, and
"ε = 0.0204081" promises that every error below it is harmless; rounding to the
nearest decimal can overstate either (1/49 = 0.0204081632… is 0.0204082 to six
digits, and an error of 0.0204082 is not harmless). So a number that backs a
claim is printed with :func:`fmt_down` when the claim is a guarantee (a tolerance,
a capacity, a margin, a fraction kept) and with :func:`fmt_up` when it bounds
something bad from above (a cost, a residual, an upper bound, an error that is
enough to do harm):

- ``fmt_down(x, digits)``: the largest decimal with ``digits`` significant digits
  that is <= x;
- ``fmt_up(x, digits)``: the smallest one >= x;
- with ``decimals=`` instead, a fixed number of decimal places (for percentages).

The text looks like ``format(x, f".{digits}g")`` (trailing zeros dropped,
exponent form below 1e-4 and from 10**digits) and is the same whenever that
rounding happens to go the safe way. Both are exact for ``int``, ``Fraction``,
``Decimal`` and ``float`` — a float is the binary number it holds, so
``fmt_up(0.1, 4)`` is ``'0.1001'`` (the double nearest 0.1 is 0.1000000000000000055…);
give the exact value (a ``Fraction``) where there is one.

>>> from fractions import Fraction
>>> fmt_down(Fraction(1, 49), 6), fmt_up(Fraction(1, 49), 6)
('0.0204081', '0.0204082')
>>> fmt_down(2 / 3, 4), fmt_up(2 / 3, 4), fmt_down(-2 / 3, 4), fmt_up(-2 / 3, 4)
('0.6666', '0.6667', '-0.6667', '-0.6666')
>>> fmt_down(1, 4), fmt_up(0.0), fmt_down(123456789), fmt_up(Fraction(-1, 3 * 10**7))
('1', '0', '1.234e+08', '-3.333e-08')
>>> fmt_up(9.99999, 4), fmt_down(0.99949, decimals=1), fmt_up(float("inf"))
('10', '0.9', 'inf')
"""
from __future__ import annotations

import decimal
import math
from decimal import ROUND_CEILING, ROUND_FLOOR, Decimal
from fractions import Fraction
from numbers import Integral

__all__ = ["fmt_down", "fmt_up", "to_exact"]


def to_exact(x) -> Fraction | float:
    """``x`` as an exact ``Fraction`` (ints, Fractions, Decimals, finite floats and numpy scalars),
    or the float itself when it is infinite or NaN."""
    if isinstance(x, bool):
        raise TypeError(f"expected a number, got {x!r}")
    if isinstance(x, Fraction):
        return x
    if isinstance(x, Integral):
        return Fraction(int(x))
    if isinstance(x, Decimal):
        return Fraction(x) if x.is_finite() else float(x)
    if hasattr(x, "item") and not isinstance(x, float):      # numpy scalar
        return to_exact(x.item())
    f = float(x)
    return Fraction(f) if math.isfinite(f) else f


def _directed(q: Fraction, digits: int, decimals: int | None, down: bool) -> Decimal:
    """q rounded down (``down``) or up, exactly: to ``decimals`` places, else to ``digits`` significant digits."""
    if decimals is not None:
        scaled = q * 10**decimals
        k = math.floor(scaled) if down else math.ceil(scaled)
        return Decimal(f"{k}E-{decimals}")          # from the string: exact, no context rounds it
    ctx = decimal.Context(prec=digits, rounding=ROUND_FLOOR if down else ROUND_CEILING,
                          Emax=decimal.MAX_EMAX, Emin=decimal.MIN_EMIN)
    return ctx.divide(Decimal(q.numerator), Decimal(q.denominator))     # correctly rounded, that way


def _text(d: Decimal, digits: int) -> str:
    """``d`` (at most ``digits`` significant digits) in the style of ``format(float, '.{digits}g')``."""
    if d.is_zero():
        return "0"
    sign, ds, exp = d.as_tuple()
    s = "".join(map(str, ds)).rstrip("0") or "0"
    exp += len(ds) - len(s)                      # value = ±int(s)·10^exp, s without trailing zeros
    x = exp + len(s) - 1                         # 10^x <= |value| < 10^(x+1)
    if -4 <= x < digits:
        if exp >= 0:
            body = s + "0" * exp
        elif -exp >= len(s):
            body = "0." + "0" * (-exp - len(s)) + s
        else:
            body = s[:exp] + "." + s[exp:]
    else:
        body = s[0] + ("." + s[1:] if len(s) > 1 else "") + f"e{'-' if x < 0 else '+'}{abs(x):02d}"
    return ("-" if sign else "") + body


def _fmt(x, digits: int, decimals: int | None, down: bool) -> str:
    if not isinstance(digits, int) or digits < 1:
        raise ValueError(f"digits: expected a positive integer, got {digits!r}")
    if decimals is not None and (not isinstance(decimals, int) or decimals < 0):
        raise ValueError(f"decimals: expected an integer >= 0, got {decimals!r}")
    q = to_exact(x)
    if isinstance(q, float):                     # inf, -inf, nan: nothing to round
        return str(q)
    d = _directed(q, digits, decimals, down)
    if decimals is not None:
        return f"{d:.{decimals}f}" if not d.is_zero() else f"{0:.{decimals}f}"
    return _text(d, digits)


def fmt_down(x, digits: int = 4, *, decimals: int | None = None) -> str:
    """``x`` rounded down (towards −∞) to ``digits`` significant digits, or to ``decimals`` places.

    For a guarantee: a tolerance, a capacity, a margin, a fraction of postures kept.
    """
    return _fmt(x, digits, decimals, True)


def fmt_up(x, digits: int = 4, *, decimals: int | None = None) -> str:
    """``x`` rounded up (towards +∞) to ``digits`` significant digits, or to ``decimals`` places.

    For an upper bound on something bad: a cost, a residual, an upper bound, an error that suffices to do harm.
    """
    return _fmt(x, digits, decimals, False)
