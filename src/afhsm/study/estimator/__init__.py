"""The estimator study: diagnostics and Eq (55) along the runs (:mod:`.runs`), its figures and report section (:mod:`.figures`).

Nothing is imported here: each module is loaded by the command that needs it.
"""
