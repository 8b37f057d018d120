# One entry point for users and CI. `make test` and `make sweep` work on a fresh clone:
# they create .venv from pyproject.toml when it is missing or older than pyproject.toml.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
export MPLBACKEND := Agg

.PHONY: venv test test-fast sweep smoke figures convergence bench golden golden2d clean standard sweep2d figures2d standard2d strength paper2d

venv: $(STAMP)

# Numba's cache (.numba_cache/numba-<digest of the Numba layer's sources>) is chosen by the
# package itself on import (pipeline/numba_cache.py), for make and for direct calls alike.

# pip byte-compiles every installed module one file after another (28 of the install's 44 s
# here); compileall does the same on every core (17 s on two). The .pyc files matter: with
# PYTHONDONTWRITEBYTECODE set (as on this machine) no import would ever write them, and every
# process (the sweep, its workers, each test's subprocess) would compile pandas, xarray, dask
# and matplotlib from source again, 4-6 s each.
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet --no-compile -e '.[test]'
	$(PY) -c "import compileall, sysconfig; compileall.compile_dir(sysconfig.get_paths()['purelib'], quiet=2, workers=0)"
	touch $(STAMP)

## run the whole test suite (what CI runs), in TEST_PROCESSES pytest processes (pytest-xdist),
## each test file in one of them (a file's fixtures are built once); `make test TEST_PROCESSES=1`
## runs it in one
TEST_PROCESSES ?= 2
PYTEST := $(PY) -m pytest -q -n $(TEST_PROCESSES) --dist loadfile
test: $(STAMP)
	$(PYTEST)

## the fast tier only (no Dask clusters, no end-to-end sweeps)
test-fast: $(STAMP)
	$(PYTEST) -m "not slow"

## the main job: the default study on a local Dask cluster, then aggregation
sweep: $(STAMP)
	$(PY) -m pipeline sweep studies/sweep.yaml
	$(PY) -m pipeline aggregate results/sweep

## the 2D studies (planar cases, the impact, Noh) on one local Dask cluster (one start-up and warm-up,
## their runs submitted together, longest first), then their aggregation in one process (the sweep
## scored the runs already); docs/sweep.md, 2D studies, gives the measured time
STUDIES_2D := planar2d impact2d noh2d
sweep2d: $(STAMP)
	$(PY) -m pipeline sweep $(STUDIES_2D:%=studies/%.yaml)
	$(PY) -m pipeline aggregate $(STUDIES_2D:%=results/%)

## the 2D standard problems with exact solutions (Sedov-Taylor, Gresho-Chan, Saitoh-Makino's
## square, Noh): studies/standard2d.yaml and its aggregation (report: results/standard2d/report.md)
standard2d: $(STAMP)
	$(PY) -m pipeline sweep studies/standard2d.yaml
	$(PY) -m pipeline aggregate results/standard2d

## a study of a few seconds, for a first look
smoke: $(STAMP)
	$(PY) -m pipeline sweep studies/smoke.yaml
	$(PY) -m pipeline aggregate results/smoke

## the paper's figures 1-6 and the figures beyond the paper (convergence included)
figures: $(STAMP)
	$(PY) -m pipeline sweep studies/paper.yaml
	$(PY) -m pipeline sweep studies/convergence.yaml
	$(PY) -m pipeline aggregate results/convergence
	$(PY) -m pipeline figures

## the 2D answer: studies/figures2d.yaml (96 small 2D runs) and its 1D counterparts at the same
## spacing (studies/match1d.yaml, 72 runs), skipping finished runs, then the 2D figures and
## results/figures/2d/README.md. From scratch about 20 min on 2 shared cores (Noh at refine 2 and
## test2's equal-mass lattice of ~11,000 particles dominate); a second call only redraws (~1 min)
FIGURES2D_STUDIES := figures2d match1d
figures2d: $(STAMP)
	for s in $(FIGURES2D_STUDIES); do $(PY) -m pipeline sweep studies/$$s.yaml || exit $$?; done
	for s in $(FIGURES2D_STUDIES); do $(PY) -m pipeline aggregate results/$$s || exit $$?; done
	$(PY) -m pipeline figures --2d

## test1 in 2D at the paper's own spacing 1/400 (studies/paper2d.yaml, 32 runs) and its 1D
## counterpart (studies/paper2d-1d.yaml), then their 2D answer in results/figures/2d-paper/
PAPER2D_STUDIES := paper2d paper2d-1d
paper2d: $(STAMP)
	for s in $(PAPER2D_STUDIES); do $(PY) -m pipeline sweep studies/$$s.yaml || exit $$?; done
	for s in $(PAPER2D_STUDIES); do $(PY) -m pipeline aggregate results/$$s || exit $$?; done
	$(PY) -m pipeline figures --2d --planar-dir results/paper2d --match-dir results/paper2d-1d \
	  --impact-dir results/paper2d --noh-dir results/paper2d --standard-dir results/paper2d \
	  --out results/figures/2d-paper

convergence: $(STAMP)
	$(PY) -m pipeline sweep studies/convergence.yaml
	$(PY) -m pipeline aggregate results/convergence

## the standard problems (Toro's tests, water-air, Noh, Woodward-Colella, impacts) with the CFL
## step: wc-blast's reference run first when missing, then the study and its aggregation
standard: $(STAMP)
	$(PY) -m pipeline reference wc-blast --if-missing
	$(PY) -m pipeline sweep studies/standard.yaml
	$(PY) -m pipeline aggregate results/standard

## elastic-plastic strength (1D): schemes x alpha_p x alpha_v x refine on ep-piston and flyer-cu,
## then layered-plate's reference run when missing and schemes x layouts x alpha_p x artificial stress on it
strength: $(STAMP)
	$(PY) -m pipeline reference layered-plate --if-missing
	$(PY) -m pipeline sweep studies/strength.yaml
	$(PY) -m pipeline aggregate results/strength

## speed: ns per particle-step (1D schemes; 2D lattice, Noh, a blast with a tenfold range of h, the
## impact, 1 and 2 threads, memory per particle), exact-solution time, sweep throughput, strength's
## cost; `make bench AB=REV`: the working tree against git revision REV instead, side by side (ratios)
bench: $(STAMP)
	$(PY) -m pipeline bench $(if $(AB),--ab $(AB))

## regenerate tests/golden/golden_1d.npz: deliberately, only when a change of results is intended
golden: $(STAMP)
	$(PY) -m tests.golden.make_golden

## regenerate tests/golden/golden_2d.npz (the 2D runs): deliberately, as `make golden`
golden2d: $(STAMP)
	$(PY) -m tests.golden.make_golden2d

clean:
	rm -rf .numba_cache .pytest_cache
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
