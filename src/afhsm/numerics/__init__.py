"""Numerics: the deterministic elementary functions (:mod:`afhsm.numerics.detmath`), the numba
target and keyed cache (:mod:`afhsm.numerics._numba_cache`) and the kernels' work-array pool.

Every number that reaches a result is computed from these, so that the bits do not depend on the
CPU, its libm or the architecture.  Imports only :mod:`afhsm.plumbing`."""
