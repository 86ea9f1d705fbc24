"""Engine: the compiled closed loop (:mod:`afhsm.engine._kernel`; on lanes :mod:`afhsm.engine._lanes`,
:mod:`afhsm.engine._lane_loop`, :mod:`afhsm.engine._lane_ops`), the a priori gain design
(:mod:`afhsm.engine.design`, :mod:`afhsm.engine._design`, :mod:`afhsm.engine._design_lanes`,
:mod:`afhsm.engine._scalar_model`, :mod:`afhsm.engine._spline`), the setup (:mod:`afhsm.engine.setup`),
the runs without a record (:mod:`afhsm.engine.batch`) and the public :func:`afhsm.simulate`
(:mod:`afhsm.engine.simulate`, which re-exports both), ``afhsm run`` and provenance.

Imports :mod:`afhsm.config`, :mod:`afhsm.physics` and the layers below."""
