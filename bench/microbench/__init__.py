"""pytest-benchmark micro-benchmarks (`make microbench`); not part of `make test`."""
