"""The summary table of the paper's runs (:mod:`.table`) and its HTML rendering (:mod:`.html`).

Nothing is imported here: each module is loaded by the command that needs it.
"""
