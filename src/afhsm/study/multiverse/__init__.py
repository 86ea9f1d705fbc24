"""The multiverse: every unstated choice varied (:mod:`.runs`), judged (:mod:`.analysis`), its command line (:mod:`.cli`), figures (:mod:`.figures`, :mod:`.specification_curve`) and the finding's sentences (:mod:`.finding`).

Nothing is imported here: each module is loaded by the command that needs it.
"""
