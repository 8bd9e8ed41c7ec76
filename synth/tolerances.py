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
#: producing τ: for every joint i the exact |(Bξ)_i − τ_i| (rational arithmetic
#: on the doubles) must be at most RESIDUAL_TOL · (|τ_i| + Σ_j |b_ij ξ_j|), the size
#: of the terms summed for that joint. Relative to the data, never to the tension limits (relative to a
#: limit of 1e8, (0, 0) would pass for τ = (0.1, −0.2)). The solvers' answers are polished
#: by a least-squares correction to about 1e-15 of that size; 1e-9 leaves six
#: orders of margin, and a residual a billionth of the torques involved is far
#: below any actuator's resolution.
RESIDUAL_TOL = 1e-9

# ---------------------------------------------------------------- realiser
# The realiser works in internal units (r_max = t_max = 1, entries in [-1, 1]). Its floats only
# *propose* a matrix: the reported one is rounded, and its signs and figures recomputed exactly,
# so these thresholds decide speed and robustness, never a reported sign.

#: Batched cofactors cof(M) = det(M)·M⁻ᵀ are used when |det M| > COFACTOR_INVERSE_TRUST · Hadamard
#: bound: the inverse then loses at most about 1e6·eps ≈ 2e-10 relative accuracy, far below what a
#: gradient needs. Nearer to singular the cofactors come from the SVD instead (no division by σ_min).
COFACTOR_INVERSE_TRUST = 1e-6

#: A hyperplane normal u_S (cofactors of n−1 columns) with ‖u_S‖ <= SPAN_TOL · max|b_ij|^(n−1)
#: counts as zero: S does not span a hyperplane and gives no facet. Rounding errors of the
#: determinants are about n·eps ≈ 1e-15 of that scale, so 1e-12 is three orders above noise and
#: far below any normal of a matrix the realiser keeps (its minors are >= δ ≈ 1e-2).
SPAN_TOL = 1e-12

#: Torque-box support φ(u) = Σ τ_i|u_i| is kept >= BOX_PHI_FLOOR · ‖u‖ · max τ_i, so a normal
#: along a joint with zero required torque does not divide by zero (it is then barely binding).
BOX_PHI_FLOOR = 1e-9

#: Guards a division or a power against an exact zero (smallest positive normal double ≈ 2.2e-308).
TINY = 1e-300

#: Entries of the cyclic start with |b| < CYCLIC_ZERO are cos(kθ) that are exactly 0 in exact
#: arithmetic (float cos(π/2) = 6e-17); 1e-12 is far above that noise and far below any nonzero
#: entry (>= sin(π/2m) ≈ 1/m).
CYCLIC_ZERO = 1e-12

#: An entry whose bounds are closer than FREE_TOL is fixed (a mask's 0, or lo = hi): left out of
#: the LPs and of SLSQP, which dislike empty intervals. Entries are O(1), so 1e-15 is a few ulps.
FREE_TOL = 1e-15

#: A model step that predicts less than PRED_TOL · max(1, |f|) improvement is no step (the LP's own
#: accuracy is about 1e-8; below 1e-12 relative the prediction is pure noise).
PRED_TOL = 1e-12

#: Ridge added to the Gauss–Newton normal matrix J Jᵀ of :func:`synth.realise.feasible_starts`, so
#: that rows of dependent minors stay solvable; 1e-9 against entries O(1)–O(100) changes no step.
GN_RIDGE = 1e-9

#: Absolute slack on the feasibility target 1.5·δ: the LP meets its rows to ~1e-9, so a start at
#: 1.5·δ − 1e-10 has reached it.
FEAS_SLACK = 1e-9

#: A start has reached the margin when its worst signed minor is >= δ·(1 − MARGIN_REACHED); the
#: SLP's last step is linearised, so it lands within ~1e-7 relative of its target.
MARGIN_REACHED = 1e-6

#: A rounded matrix keeps the margin when every σ·D_S >= δ·(1 − MARGIN_KEEP) + MARGIN_KEEP_ABS: a
#: relative 1e-9 (the float determinant of a rounded matrix is accurate to ~1e-15 relative, the
#: exact check that follows decides the signs) and 1e-15 absolute for δ = 0.
MARGIN_KEEP = 1e-9
MARGIN_KEEP_ABS = 1e-15

#: Relative objective changes are measured against max(|f|, OBJECTIVE_FLOOR): a capacity of 0 then
#: still allows a loss of 1e-6·ROUND_LOSS instead of none (rounding), and against
#: max(|f|, STALL_FLOOR) for the SLP's stall test (an objective near 0 is not "stalled" by noise).
OBJECTIVE_FLOOR = 1e-6
STALL_FLOOR = 1e-9

#: SLSQP's ``ftol``: as small as it accepts, so that it stops on its iteration limit or on no
#: progress, not on a relative change of the objective (the rows are re-checked exactly anyway).
SLSQP_FTOL = 1e-16

#: A polish round that gains less than POLISH_GAIN_TOL · max(1, |f|) ends the polish (double
#: precision: nothing is left to gain).
POLISH_GAIN_TOL = 1e-15

# ---------------------------------------------------------------- export
#: ``synth export`` reads the written MuJoCo model back and accepts it only when every moment arm is
#: within EXPORT_RTOL of its entry of B, relative to that entry (minor signs and level are compared
#: exactly besides). MuJoCo's pulley geometry carries ~1e-16 of the link length, i.e. ~1e-15 of an
#: entry of B's largest size (measured: 1.2e-15 on a 3 × 7 design at every posture of the range);
#: 1e-8 accepts entries down to ~1e-7 of their column's largest and refuses an entry the
#: simulator turns into something else (an entry 1e-7 reads back as 0).
EXPORT_RTOL = 1e-8
