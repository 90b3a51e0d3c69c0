"""What this process may allocate, and a clear ProblemError before an array that would not fit: a terrain's grid
or a reference graph, estimated from bytes per node or edge measured with tracemalloc (bench/MEASUREMENTS.md)."""
import os
import resource

from roverbench.problems.errors import ProblemError

TERRAIN_BYTES_PER_NODE = 96     # a built problem's peak per grid node (heights, axes, spline, noise): 44-70 measured
GRAPH_BYTES_PER_EDGE = 80       # the reference graph's peak per edge (ends, costs, the sparse matrix): 66 measured


def available():
    """Bytes this process may use: the machine's memory, or the address-space cap (RLIMIT_AS) when lower."""
    total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    return total if soft == resource.RLIM_INFINITY else min(total, soft)


def size(nbytes):
    """A size for messages: "1.4 TiB", "300 MiB"."""
    for unit, scale in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if nbytes >= scale:
            return f"{nbytes / scale:.3g} {unit}"
    return f"{int(nbytes)} B"


def require(nbytes, what, remedy):
    """ProblemError naming `what`, its estimated size, this process's limit and `remedy`, when nbytes > limit."""
    limit = available()
    if nbytes > limit:
        raise ProblemError(f"{what} needs about {size(nbytes)}, more than the {size(limit)} this process may use: "
                           f"{remedy}")
