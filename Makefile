# Everything runs in hydrofold's FEniCSx environment through env/run (bootstraps on first use).
RUN := env/run
MPI_RANKS ?= 2
# Serial tests in parallel processes (pytest-xdist), one per core; a module's tests share one.
TEST_WORKERS ?= auto
# Scene runs the serial and the MPI half share (tests/conftest.py, scene_run: the MPI half
# compares its 2-rank runs with the serial ones); test-serial starts it afresh.
export HYDROFOLD_TEST_RUNS ?= $(CURDIR)/.scratch/test-runs
# The two halves of a tier, each followed by its marker expression (-m).
PYTEST_SERIAL := $(RUN) python3 -m pytest -p no:cacheprovider -n $(TEST_WORKERS) --dist loadgroup --durations=30 -m
# A hang inside an MPI call never runs the signal method's handler: the thread method does.
PYTEST_MPI := $(RUN) mpirun -n $(MPI_RANKS) python3 -m pytest -p no:cacheprovider --timeout=900 --timeout-method=thread --durations=15 -m

.PHONY: test test-all test-slow test-env test-serial test-mpi test-light demo bench bench-report bootstrap lint docker-check

# `make test` is the quick check (under 12 min on 2 cores from nothing, the environment build
# included: README): every test not marked slow (pyproject.toml). `make test-slow` runs those
# (the machines, the demos but the square's, every CI scene's 2-rank equality, Mansfield's
# disc, the long resumed and hard paths), reusing `make test`'s scene runs; `make test-all`
# both, as CI does.
test: test-env test-serial test-mpi

test-all: test test-slow

test-slow: test-env
	$(PYTEST_SERIAL) slow
	$(PYTEST_MPI) "mpi and slow"

# From the host: paths named outside the repository are shared with the environment; a
# real full disk (a small tmpfs bubblewrap mounts) fails a run with one honest line.
test-env:
	env/check-paths
	env/check-full-disk

test-serial:
	rm -rf "$(HYDROFOLD_TEST_RUNS)"
	$(PYTEST_SERIAL) "not slow"

test-mpi:
	$(PYTEST_MPI) "mpi and not slow"

# The tests that need no FEniCSx (schema, swelling, analytic bilayer, CLI), on the python3 on
# PATH with numpy, scipy, matplotlib and pytest; modules marked dolfinx are not collected.
test-light:
	python3 -m pytest -p no:cacheprovider -m "not dolfinx"

demo:
	$(RUN) hydrofold run square

# Speed against error (benchmarks/bench.toml's cases, about 40 min on one core here), then
# the generated section of benchmarks/RESULTS.md and benchmarks/results/pareto.png.
bench:
	$(RUN) python3 benchmarks/bench.py run
	$(MAKE) bench-report

bench-report:
	$(RUN) python3 benchmarks/bench.py report

bootstrap:
	env/bootstrap

lint:
	ruff check hydrofold tests demos benchmarks

docker-check:
	env/check-dockerfile
