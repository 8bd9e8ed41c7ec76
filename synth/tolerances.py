"""Named numerical tolerances, in one place (each with why it has its value).

Every *sign* that decides a result (a minor, a side of a hyperplane, a rank)
is decided exactly: floating point is used only where its answer is certain,
and everything else is recomputed in exact rational arithmetic.
"""

#: A floating-point determinant ``d`` of an n×n minor is trusted for its sign
#: only when ``|d| > SIGN_TRUST * H`` with ``H`` the Hadamard bound (product
#: of column norms). LU with partial pivoting has backward error about
#: ``n * eps * growth``; with eps = 2.2e-16, n ≤ 20 and growth far below 1e3
#: this stays under 1e-11, so 1e-9 leaves two orders of margin. Minors below
#: it are recomputed exactly (fraction-free Bareiss on the integer matrix).
SIGN_TRUST = 1e-9

#: Feasibility tolerance passed to LP solvers (HiGHS) whose answers are only
#: *guesses*: every certificate built from them is re-verified exactly.
LP_TOL = 1e-9

#: Relative residual a tension distribution may have and still be reported as
#: producing τ: the exact ‖Bξ − τ‖∞ (rational arithmetic on the doubles) must be
#: at most RESIDUAL_TOL · max_i (|τ_i| + Σ_j |b_ij ξ_j|), the size of the terms
#: summed. Relative to the data, never to the tension limits (a limit of 1e8
#: once let (0, 0) pass for τ = (0.1, −0.2)). The solvers' answers are polished
#: by a least-squares correction to about 1e-15 of that size; 1e-9 leaves six
#: orders of margin, and a residual a billionth of the torques involved is far
#: below any actuator's resolution.
RESIDUAL_TOL = 1e-9
