"""Two stores compared cell by cell: the checks and their statistics, the thresholds, the text and
JSON verdicts, and the gate's measured power."""
