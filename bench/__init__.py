"""The harness: grid, timing, budgets, executors, storage and the command line."""
