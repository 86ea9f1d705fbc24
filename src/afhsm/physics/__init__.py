"""Physics: the paper's equations as compiled functions: the Mecanum robot (Eqs 1-10), the
cubic-spline trajectory, the fuzzy basis (Eqs 32-37, 57-68), the controllers (Eqs 25-55) and the
tracking metrics.

Imports only :mod:`afhsm.numerics` and :mod:`afhsm.plumbing`."""
