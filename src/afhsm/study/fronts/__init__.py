"""The error-versus-effort fronts: the runs (:mod:`.runs`), dominance per claim pair (:mod:`.analysis`), the figures (:mod:`.figures`).

Nothing is imported here: each module is loaded by the command that needs it.
"""
