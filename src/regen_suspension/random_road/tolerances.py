"""The tolerances of the random-road solvers (per design and batched), in one place."""

POSITION_TOL = 1e-6
"""Positions closer than this [m] count as the same lateral line or the same axle."""
STATIC_RTOL = 1e-8
"""Relative size (to the sum of the magnitudes that make it) below which a static
(random-walk) coefficient or a cancelling product counts as an exact zero."""
MAX_CONDITION = 1e6
"""cond_1 of a block's eigenvector matrix above which the batched modal solution is not used."""
MIN_GAP = 1e-6
"""Relative distance |s - lambda| / max(|s|, |lambda|) below which two blocks' modes count as
coinciding (their coupling resolvent would amplify rounding)."""
LYAPUNOV_RTOL = 1e-6
"""Largest accepted max |A P + P A^T + Q| / max |Q| of a covariance (per-design solver); the
paper sedan's are 1e-16 .. 2e-10."""
STABILITY_RTOL = 1e-6
"""A growth rate max Re(eig) >= 0 no larger than this fraction of the largest |eig| is rounding
of a (passively) stable system, reported as ill-conditioned rather than unstable."""
