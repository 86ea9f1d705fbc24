"""The plotting kit every figure and page is drawn with: :mod:`~afhsm.render.style` (the figure style,
sizes, colours of the controllers and the atomic save), :mod:`~afhsm.render.figdata` (the numbers each
figure shows, written beside its PNG), :mod:`~afhsm.render.embed` (PNGs embedded in a page) and
:mod:`afhsm.render.html` (the Jinja2 templates of every HTML page).

The figures themselves live with what they show: the paper's in :mod:`afhsm.study.paper`, each study's in
its package (``afhsm.study.<study>.figures``); the report in :mod:`afhsm.report`.  The kit imports only the
core; the studies and the report import it (import-linter's contracts in pyproject.toml,
``tests/test_import_contracts.py``).  Nothing is imported here: matplotlib is loaded only by the module
that draws.
"""
