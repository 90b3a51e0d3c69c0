"""The gradient modes a cell runs with: the kernel's exact adjoint, or the paper's forward differences
(N + 1 counted evaluations per gradient). A module of its own so that `roverbench solve --help` imports nothing."""
GRADIENTS = ("exact", "fd")
