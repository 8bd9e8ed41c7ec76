"""Stage 4 — realise: numeric matrices with a given sign pattern and the largest margins.

Given signs for some or all n×n minors of an n × m structure matrix, find a matrix B with
exactly those signs, every constrained minor at least δ in magnitude, entries within the
pulley-radius limits and an optional routing mask — and then, keeping all that, make B as
strong as possible after failures (the fault-tolerant capacity, or a torque box).

Method (sequential linear programming with a trust region, then a second-order polish):

1. *Feasibility / margin* (:mod:`~synth.realise.slp`). Around the current B each minor is
   linearised, D_S(B + Δ) ≈ D_S(B) + ⟨cof(B_S), Δ_S⟩ (:mod:`~synth.realise.differentials`). An
   LP (:mod:`~synth.realise.lp`) maximises the worst signed margin subject to the entry bounds
   and ‖Δ‖∞ ≤ ρ; the trust radius ρ grows when the true improvement matches the predicted one
   and shrinks when it does not. Several seeded starts are tried (:mod:`~synth.realise.starts`).
2. *Design for margin.* With the pattern held (σ_S·D_S ≥ δ, linearised the same way), maximise
   the fault-tolerant capacity: the smallest, over hyperplanes S spanned by n−1 columns, sides
   ± and failure sets F with |F| ≤ f, of the support value
   h = Σ_{j∉S∪F} c_j·σ_j·det[B_S, b_j] / ‖u_S‖ (:mod:`~synth.realise.facets`,
   :mod:`~synth.realise.objective`). ``objective="torque_box"`` replaces ‖u‖ by Σ_i τ_i |u_i|.
3. *Polish* (:mod:`~synth.realise.sqp`): SLSQP on the lowest facet rows, coefficients frozen.
4. *Rounding* (:mod:`~synth.realise.rounding`) to the fewest decimals that lose nothing, then
   an **exact** re-check of every sign with :func:`synth.verify.verify_signs`: a matrix that
   fails is never reported. A pattern that violates a three-term Grassmann–Plücker relation is
   not a chirotope and is reported as impossible without any numerics.

:func:`realise` (:mod:`~synth.realise.api`) drives these stages; its tuning is
:class:`synth.settings.RealiseSettings`.
"""
from synth.realise.api import realise
from synth.realise.facets import Facets, fault_tolerant_capacity_fast
from synth.realise.lp import LP_BACKENDS
from synth.realise.result import Realisation
from synth.realise.setup import OBJECTIVES
from synth.realise.sqp import POLISHERS
from synth.realise.starts import STRATEGIES, cyclic_start, feasible_starts

__all__ = ["Facets", "LP_BACKENDS", "OBJECTIVES", "POLISHERS", "Realisation", "STRATEGIES", "cyclic_start",
           "fault_tolerant_capacity_fast", "feasible_starts", "realise"]
