"""The paper's own figures: Figures 3-22 (:mod:`.figures`) and Figures 1 and 2 (:mod:`.diagrams`).

Nothing is imported here: each module is loaded by the command that needs it.
"""
