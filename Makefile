# Every target bootstraps the virtual environment in .venv/ when it is missing.
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed-stamp
BENCH   := build/bench
PYTHON  ?= python3

.PHONY: all derive generate sim report test ci check lint bench bench-sim bench-sweep sampling estimation plant-study skid-identification estimator-cost sweep-example misra prove mcu docs clean

# derive, generate, simulate both paper scenarios, report
all: derive generate sim report

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[dev]'
	touch $(STAMP)

# rederive the paper, check every claim: generated/derivation/, compared with derive/expected.json
derive: $(STAMP)
	$(BIN)/trackslip derive

# the C (double, float32), Python, API and CMake trees of generated/ from the derived model
generate: $(STAMP)
	$(BIN)/trackslip generate

# both paper scenarios on the c backend: build/sim/NAME/
sim: $(STAMP)
	$(BIN)/trackslip simulate --scenario paper-linear --out build/sim/paper-linear
	$(BIN)/trackslip simulate --scenario paper-circular --out build/sim/paper-circular

# generated/report/: Section 4's figures, the variants, the numerics and the derivation audit
report: $(STAMP)
	$(BIN)/trackslip report

# ruff over the repository
lint: $(STAMP)
	$(BIN)/ruff check .

# pytest-xdist over every core; an xdist_group keeps a module with expensive fixtures on one worker
PYTEST_XDIST := -n auto --dist loadgroup
FAST         := not slow and not mcu and not certify and not cmake

# everything but the slow studies (MCU, certification and CMake tests included): the MCU tests
# build, run and count the firmware and assert make mcu's budgets themselves
test: $(STAMP) lint
	$(BIN)/python -m pytest $(PYTEST_XDIST) -m "not slow"

# everything, the slow studies included: what CI runs (.ci/run)
ci: $(STAMP) lint
	$(BIN)/python -m pytest $(PYTEST_XDIST)

# the everyday loop: lint and the fast tests (no slow, MCU, certification or CMake tests)
check: $(STAMP) lint
	$(BIN)/python -m pytest $(PYTEST_XDIST) -m "$(FAST)"

# derive time and ns per controller call per backend: build/bench/{derive,controller_calls}.json
bench: $(STAMP)
	$(BIN)/python -m trackslip_gen.bench.derive_time
	$(BIN)/python -m trackslip_gen.bench.controller_calls

# wall time and accuracy of the 80 s scenario per backend and integrator: build/bench/sim.json
bench-sim: $(STAMP)
	$(BIN)/python -m trackslip_gen.sim.bench

# the sweep against JAX + diffrax (the optional [bench] extra), and a 10^5-run campaign
bench-sweep: $(STAMP)
	$(BIN)/python -m pip install -q -e '.[bench]'
	$(BIN)/python -m trackslip_gen.bench.sweep

# the campaign sweeps/example.toml on a LocalCluster: build/sweep/example/
sweep-example: $(STAMP)
	$(BIN)/trackslip sweep sweeps/example.toml --out build/sweep/example

# the sampled loop (controller.period, measurement.delay), both scenarios and laws: build/bench/sampling.json
sampling: $(STAMP)
	$(BIN)/python -m trackslip_gen.bench.sampling

# the loop through the slip estimator against true and wheel-odometry velocity: build/bench/estimation.json
estimation: $(STAMP)
	$(BIN)/python -m trackslip_gen.bench.estimation

# the skid EKF replayed on MuJoCo runs against the engine's slips: build/bench/skid_identification.json
skid-identification: $(STAMP)
	$(BIN)/python -m trackslip_gen.bench.skid_identification

# each estimator kernel (slip and skid EKF) counted alone on the QEMU Cortex-M4F:
# build/bench/estimator_cost.json
estimator-cost: $(STAMP)
	$(BIN)/python -m trackslip_gen.bench.estimator_cost

# the shipped controller on the MuJoCo plant: build/bench/plant_study.json, then docs/plant-study/
# rendered from it
plant-study: $(STAMP)
	$(BIN)/python -m trackslip_gen.bench.plant_study
	$(BIN)/python -m trackslip_gen.report.plant_study $(BENCH)/plant_study.json

# MISRA C:2012 on generated/c and generated/c_f32 (cppcheck): generated/misra/
misra: $(STAMP)
	$(BIN)/python -m trackslip_gen.certify.misra

# Frama-C Eva on harnesses of the C API, both precisions: generated/proof/
prove: $(STAMP)
	$(BIN)/python -m trackslip_gen.certify.prove

# cross-build the closed-loop firmware (Cortex-M3/M4F/M7), run it on QEMU, count, size, stack:
# build/mcu/report.json (its budgets are the MCU tests' too)
mcu: $(STAMP)
	$(BIN)/python -m trackslip_gen.mcu

# the documentation site: the generated pages of docs/ (reference, benchmarks from docs/data/bench/),
# then mkdocs build --strict into build/site/
docs: $(STAMP)
	$(BIN)/python -m trackslip_gen.docs
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict

# remove build/ and the test caches
clean:
	rm -rf build .pytest_cache .hypothesis
