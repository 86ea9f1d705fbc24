"""The control-rate study: errors and effort against the control rate (:mod:`.runs`), its figure (:mod:`.figures`).

Nothing is imported here: each module is loaded by the command that needs it.
"""
