"""What the report reads: the normalized store, the problem classes, shared aggregates (f_L,
medians), first-hit costs and rounded numbers."""
