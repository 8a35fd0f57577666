"""The reproduction of the paper's Section 6 (showyourwork layout: data, one script per figure, claims).

``workbench repro section6 --out DIR`` runs :func:`paper_repro.section6.run`.
"""
