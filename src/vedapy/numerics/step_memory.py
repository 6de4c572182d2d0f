"""The step memory of the integrate loop: each period's accepted steps cap the step
sizes proposed at the same phase of the next period.

A period-by-period integration of a driven cantilever in steady state (or one that
changes slowly, as Z approaches) follows nearly the same path every period, and so the
error estimate needs small steps at the same places every period: the steepening van
der Waals force before contact, the Hertz corners at entry and exit. The step-size
controller learns of them only from rejected trials, a quarter of the trials of a
tapping cycle of am-approach-basic/1 at rtol 1e-8. Remembering what the error allowed
at each phase of the last period removes most of those rejections (20 % fewer
right-hand-side evaluations on that example, benchmarks/README.md, session 7).

The memory only proposes steps: the error estimate accepts or rejects every step as
before. Its rows live in the loop's work array (numerics.integrate.work_array), so the
memory carries over from one call of the loop to the next. The loop switches it off
for the rest of a period when a capped step's error shows the cap was wrong by more
than MEMORY_MISS (the motion left the previous period's path), and the caller leaves
it off where a period is not a repeating motion (force-distance output intervals,
bimodal drives).
"""
from __future__ import annotations

from .jit import kernel

STEP_MEMORY = 512      # accepted steps of a period remembered (further ones: not capped)
MEMORY_GROWTH = 1.35   # a step may exceed the size its predecessor allowed by this factor
MEMORY_MISS = 3.0      # a capped step whose error allowed this factor more: memory off


@kernel
def memory_new_period(mem):
    """At the start of a period, the steps recorded in the one that ended become the
    previous period's (mem[0, 0]: count of the current, mem[0, 1]: of the previous;
    mem[0, 2]: the memory's switch, 1 on)."""
    nc = int(mem[0, 0])
    for j in range(nc):
        for i in range(3):
            mem[1 + j, i] = mem[1 + STEP_MEMORY + j, i]
    mem[0, 1] = nc
    mem[0, 0] = 0


@kernel
def memory_record(mem, phase_start, phase_end, h_allowed):
    """Record an accepted step (its span in period phase [0, 1]) and the size its error
    estimate allowed there (what the controller proposes next)."""
    nc = int(mem[0, 0])
    if nc < STEP_MEMORY:
        r = 1 + STEP_MEMORY + nc
        mem[r, 0] = phase_start
        mem[r, 1] = phase_end
        mem[r, 2] = h_allowed
        mem[0, 0] = nc + 1


@kernel
def memory_cap(mem, phase, h, period, j0):
    """The proposed step h, capped by what the previous period allowed at the same phase.

    The step from `phase` may be at most MEMORY_GROWTH times the size that the previous
    period's step covering this phase allowed, and may run up to but not into a later
    region whose allowance is smaller. Phases beyond the remembered steps are not capped.

    Returns (h, j0, predicted): j0 is the first remembered step that ends after `phase`
    (phases increase within a period, so the search resumes there); `predicted` is
    True when an allowance set the cap (a prediction of the error, which the accepted
    step's error then tests), False when h is unchanged or stops at a region's start.
    """
    n_prev = int(mem[0, 1])
    while j0 < n_prev and mem[1 + j0, 1] <= phase:
        j0 += 1
    cap = h / period
    predicted = False
    j = j0
    if j < n_prev and mem[1 + j, 0] <= phase:
        allowed = MEMORY_GROWTH * mem[1 + j, 2] / period
        if allowed < cap:
            cap = allowed
            predicted = True
        j += 1
    while j < n_prev and mem[1 + j, 0] < phase + cap:
        start = mem[1 + j, 0] - phase
        allowed = MEMORY_GROWTH * mem[1 + j, 2] / period
        if allowed < cap:
            cap = max(start, allowed)
            predicted = allowed >= start
        j += 1
    return min(h, cap * period), j0, predicted
