"""Exact next to resonance: the two reproducers that broke the particular-solution method.

1. Undamped (c = 0), omega on a natural frequency to 1e-14: the harmonic
   particular solution was the difference of huge numbers; the flow now sums
   the forcing block without dividing by (i omega I - A).
2. A light wheel on a stiff tyre just above its hop frequency: a chaotic
   motion, where rounding grows by ~e^16 in 2 s.  Agreement to 1e-9 up to
   1 s; beyond that two tight runs of the oracle disagree with each other as
   much as with us, and the attractor's exponent is positive.
"""

import numpy as np
from reference import reference

from halfcar import Road, VehicleParams, bifurcation_diagram, simulate


def test_undamped_resonance_case():
    v = VehicleParams(c=0.0)
    omega = 62.96474466289897
    ours = simulate(v, Road.equal(0.01, omega), 5.0, 2001)
    ref = reference(v, 0.01, 0.01, omega, 5.0, 2001)
    assert ours.n_events == len(ref.events)
    assert np.abs(ours.q - ref.y[:, :4]).max() <= 1e-9


def test_stiff_tyre_case_agrees_until_chaos_takes_over():
    v = VehicleParams(m1=20.0, m2=20.0, kt=6e5, c=200.0)
    ours = simulate(v, Road.equal(0.1, 175.0), 2.0, 801)
    ref = reference(v, 0.1, 0.1, 175.0, 2.0, 801, rtol=1e-13, atol=1e-16, max_step=2e-5)
    err = np.abs(ours.q - ref.y[:, :4]).max(axis=1)
    assert err[ours.t <= 1.0].max() <= 1e-9
    assert err.max() <= 1e-7  # at 2 s: the oracle's own spread is 2.5e-8 there
    chaos = bifurcation_diagram(v, 0.1, omega=[175.0], settle=50, samples=256, direction="up")
    assert chaos.period[0, 0] == 0 and chaos.chaotic[0, 0]
