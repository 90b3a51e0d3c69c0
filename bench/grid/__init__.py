"""From a TOML config to cells: validation (config.py), expansion into content-keyed cells
(expand.py), and the gradient modes a cell runs with."""
