"""The report and the texts made of every study's results: the reviewer's HTML page (:mod:`.page`, ``afhsm
report render``, its sections' data built by :mod:`.headline`, :mod:`.verdicts`, :mod:`.reference`,
:mod:`.figure_section`, :mod:`.studies` and :mod:`.appendix`), the run-dependent texts of Snakemake's report
(:mod:`.snakemake`) and README's result tables (:mod:`.readme_tables`, ``afhsm docs update``).

Nothing is imported here, so that a job running one of them hashes (and waits for) its own code only.
"""
