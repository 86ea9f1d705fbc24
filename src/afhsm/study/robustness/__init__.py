"""The robustness study: Monte Carlo, gain map, theory, saturation (:mod:`.runs`), the baselines (:mod:`.baselines`), the figures (:mod:`.figures`, :mod:`.cells`).

Nothing is imported here: each module is loaded by the command that needs it.
"""
