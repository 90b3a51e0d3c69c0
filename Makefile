# roverbench: `make bench` runs the paper's study and its report; `make test` runs the tests.
PY      := .venv/bin/python
STAMP   := .venv/.installed
export OMP_NUM_THREADS ?= 1
export OPENBLAS_NUM_THREADS ?= 1
export MKL_NUM_THREADS ?= 1
export NUMBA_NUM_THREADS ?= 1

.PHONY: test test-slow lint bench microbench baseline regress archive clean

# constraints.txt pins the versions the committed baseline was made with: cell keys carry library
# versions, so a drifting scipy would make every baseline cell "missing". Update both together.
$(STAMP): pyproject.toml constraints.txt
	test -x $(PY) || python3 -m venv .venv
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -c constraints.txt -e '.[test]'
	touch $(STAMP)

# Every core (pytest-xdist): each test builds its own tiny fixtures, so they run in any order and process.
test: $(STAMP)
	$(PY) -m pytest -q -m "not slow" -n auto --durations=10

# The slow tests (rugged-terrain reference against 4x-budget solvers, the soak test, a Dask drill): ~15 min.
test-slow: $(STAMP)
	$(PY) -m pytest -q -m slow

lint: $(STAMP)
	.venv/bin/ruff check .

bench: $(STAMP)
	.venv/bin/roverbench run bench/configs/seed.toml
	.venv/bin/roverbench report results/seed

microbench: $(STAMP)
	$(PY) -m pytest bench/microbench -q -s -p no:randomly --benchmark-autosave $(BENCH_ARGS)

# The baseline is made from a clean commit, which its meta.json names: `make regress` times that revision's code
# beside the candidate's (an A/B in one run), so only the cells' values, statuses, counts and traces are stored.
baseline: $(STAMP)
	@test -z "$$(git status --porcelain --untracked-files=no)" || \
	  { echo "make baseline: commit first (the baseline names the clean commit it was made from)"; exit 2; }
	rm -rf bench/baselines/quick
	.venv/bin/roverbench run bench/configs/quick.toml --out bench/baselines/quick --force
	rm -rf bench/baselines/quick/iterates

regress: $(STAMP)
	@tmp=$$(mktemp -d) && trap 'rm -rf "$$tmp"' EXIT && \
	.venv/bin/roverbench run bench/configs/quick.toml --out "$$tmp/quick" && \
	.venv/bin/roverbench compare bench/baselines/quick "$$tmp/quick" --fail-on-missing --ab

# The shipped study as a results archive (bench/archive, committed), so a new plugin's grid is reported against it
# in one command: roverbench report STORE --against archive:seed --archive bench/archive. Rerun when keys change.
archive: $(STAMP)
	.venv/bin/roverbench run bench/configs/seed.toml
	.venv/bin/roverbench run bench/configs/suite.toml
	rm -rf bench/archive
	.venv/bin/roverbench archive add results/seed --archive bench/archive
	.venv/bin/roverbench archive add results/suite --archive bench/archive

clean:
	rm -rf .venv results report
