# SKID reproduction: figures from stored results, tests, verification.
# Figure targets only draw from results/ and never train; specs are order-only
# prerequisites so a fresh clone's timestamps never start a run.
.DELETE_ON_ERROR:
.PHONY: all figures fig3 fig4 fig5 fig6 fig7 fig8 fig4-prior test verify reproduce smoke bench clean deps

CARGO   ?= cargo
SKID    := $(CARGO) run --release --locked --quiet --
RESULTS ?= results
FIGURES ?= figures
DATASET ?= synthetic-1d
REPRO   ?= scratch/reproduce-$(DATASET)
# Optional profile of a rerun, e.g. `make reproduce SEEDS=0..3 ITERATIONS=3000`.
SEEDS      ?=
ITERATIONS ?=
PROFILE := $(if $(SEEDS),--seeds $(SEEDS)) $(if $(ITERATIONS),--iterations $(ITERATIONS))
export CARGO_TARGET_DIR ?= $(CURDIR)/target

all: fig4

fig3 fig4 fig5 fig6 fig7 fig8: | deps
	$(SKID) figure $@ --results $(RESULTS) --out $(FIGURES)

# Fig. 4 with its 1-D row from the conditional-prior runs
# (experiments/conditioning-prior.yaml; docs/model.md, "Conditional prior").
fig4-prior: | deps
	$(SKID) figure fig4 --results $(RESULTS) --out $(FIGURES)/conditioning-prior --spec synthetic-1d=conditioning-prior

figures: | deps
	$(SKID) figure all --results $(RESULTS) --out $(FIGURES)

# The test command of the README and of .ci/run.
test: | deps
	$(CARGO) test --release --locked

# Hash check of every stored CSV and JSON against results/SHA256SUMS.
verify: | deps
	$(SKID) verify --results $(RESULTS)

# A reviewer reruns one data set's jobs into a fresh folder, collects them,
# draws its figures there, and compares the rerun with the stored results.
reproduce: | experiments/$(DATASET).yaml deps
	$(SKID) run experiments/$(DATASET).yaml $(PROFILE) --results $(REPRO)/results
	$(SKID) collect experiments/$(DATASET).yaml $(PROFILE) --results $(REPRO)/results
	$(SKID) figure all --results $(REPRO)/results --out $(REPRO)/figures
	$(SKID) verify --rerun experiments/$(DATASET).yaml $(PROFILE) --results $(RESULTS)

smoke: | experiments/smoke.yaml deps
	$(SKID) run experiments/smoke.yaml --results scratch/smoke/results
	$(SKID) collect experiments/smoke.yaml --results scratch/smoke/results

bench: | deps
	$(SKID) bench

# Debian packages the build needs (a C compiler for crates with C parts).
deps:
	@command -v cc >/dev/null 2>&1 || (apt-get update && apt-get install -y --no-install-recommends gcc)

# Never deletes results/.
clean:
	$(CARGO) clean
	rm -rf scratch
