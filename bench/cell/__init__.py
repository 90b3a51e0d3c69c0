"""One cell's solve: the counted objective a plugin receives (count, budget, trace, clock), the
timed solve itself, and the status rule the harness judges it by."""
