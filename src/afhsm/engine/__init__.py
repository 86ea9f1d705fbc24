"""Engine: the compiled closed loop (:mod:`afhsm.engine._kernel`), the a priori gain design
(:mod:`afhsm.engine.design`, :mod:`afhsm.engine._design`), the setup and the public
:func:`afhsm.simulate` (:mod:`afhsm.engine.simulate`), ``afhsm run`` and provenance.

Imports :mod:`afhsm.config`, :mod:`afhsm.physics` and the layers below."""
