"""One module per figure or table of the report: the paper's Figs. 2-5 and Table 2, convergence,
profiles, ECDFs, findings and the per-class sections."""
