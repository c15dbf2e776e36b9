# SKID reproduction: figures from stored results, tests, verification.
# Figure targets only draw from results/ and never train; specs are order-only
# prerequisites so a fresh clone's timestamps never start a run.
.DELETE_ON_ERROR:
.PHONY: all figures fig3 fig4 fig5 fig6 fig7 fig8 mocap6 fig4-prior fig7-phase-restarts test verify reproduce smoke bench clean deps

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

fig3 fig4 fig5 fig6 fig7 fig8 mocap6: | deps
	$(SKID) figure $@ --results $(RESULTS) --out $(FIGURES)

# Fig. 4 with its 1-D row from the conditional-prior runs
# (experiments/conditioning-prior.yaml; docs/model.md, "Conditional prior").
fig4-prior: | deps
	$(SKID) figure fig4 --results $(RESULTS) --out $(FIGURES)/conditioning-prior --spec synthetic-1d=conditioning-prior

# Fig. 7 with its continuous-learning panels from the runs with revivals and
# restart candidates at each phase change
# (experiments/continuous-revive-redundant-phase-restarts.yaml; issue 19).
fig7-phase-restarts: | deps
	$(SKID) figure fig7 --results $(RESULTS) --out $(FIGURES)/continuous-revive-redundant-phase-restarts --spec continuous=continuous-revive-redundant-phase-restarts

figures: | deps
	$(SKID) figure all --results $(RESULTS) --out $(FIGURES)

# The test command of the README and of .ci/run.
test: | deps
	$(CARGO) test --release --locked

# Hash check of every stored CSV and JSON against results/SHA256SUMS.
verify: | deps
	$(SKID) verify --results $(RESULTS)

# A reviewer reruns one data set's jobs into a fresh folder (each job runs
# once), collects them, draws its figures there, and compares that rerun with
# the stored results without running anything again (`skid verify --against`).
# The report at the end: each job's verdict, the rerun's wall time, the figures;
# the exit status is verify's, so a DEFECT fails the target.
reproduce: | experiments/$(DATASET).yaml deps
	@mkdir -p $(REPRO)
	@start=$$(date +%s) && \
	  $(SKID) run experiments/$(DATASET).yaml $(PROFILE) --results $(REPRO)/results && \
	  echo $$(( $$(date +%s) - start )) > $(REPRO)/rerun-wall-time-s
	$(SKID) collect experiments/$(DATASET).yaml $(PROFILE) --results $(REPRO)/results
	$(SKID) figure all --results $(REPRO)/results --out $(REPRO)/figures
	@echo "== make reproduce DATASET=$(DATASET)$(if $(strip $(PROFILE)), ($(strip $(PROFILE)))): report =="
	@$(SKID) verify --against $(REPRO)/results experiments/$(DATASET).yaml $(PROFILE) --results $(RESULTS); \
	  status=$$?; s=$$(cat $(REPRO)/rerun-wall-time-s); \
	  echo "rerun wall time: $$s s ($$((s / 60)) min $$((s % 60)) s) for skid run into $(REPRO)/results (jobs already there from an earlier call are not rerun)"; \
	  echo "redrawn figures: $(REPRO)/figures/"; \
	  exit $$status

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

# Training speed side by side with the PyTorch reference, one thread each,
# alternating, two rounds (docs/performance.md); skips the reference where
# torch is not installed. `make bench-vs-torch REFERENCE=../shared/reference/torch_skid`
REFERENCE ?= ../shared/reference/torch_skid
bench-vs-torch: | deps
	$(CARGO) build --release --locked --quiet
	python3 scripts/bench-vs-torch.py --skid $(CARGO_TARGET_DIR)/release/skid --reference $(REFERENCE)
.PHONY: bench-vs-torch
