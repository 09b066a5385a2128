# granmix — build, test, run.
#
#   make          bin/granmix and bin/granmixd
#   make test     installs missing dependencies (apt-get, as root), builds, runs every suite
#   make run      builds and starts granmixd on 127.0.0.1:8080
#   make deps     installs (or prints how to install) the Debian packages
#   make SAN=1 …  the same with AddressSanitizer + UndefinedBehaviorSanitizer (build-san/)
#   make TSAN=1 … the same with ThreadSanitizer (build-tsan/, bin-tsan/); make tsan-test
#   make lint     the layers checked (no include against them, no cycle), clang-format, cppcheck

CC      ?= cc
PREFIX  ?= /usr/local
VERSION := 0.1.0

PKGS      := gsl libcjson libmicrohttpd
DEB_BUILD := build-essential pkg-config libgsl-dev libcjson-dev libmicrohttpd-dev
DEB_TEST  := libcmocka-dev curl python3 python3-mpmath python3-numpy python3-scipy valgrind
# Tools the script suites run (tests/scripts/*.sh): wrk for load, npm (and
# Debian's nodejs with it) for the browser test, nginx and openssl for the
# reverse-proxy test, promtool (prometheus) to lint /metrics,
# systemd-analyze (systemd) to verify the unit, buildah and mmdebstrap for
# the container test.  A tool already on PATH counts as installed.
DEB_TOOLS := wrk npm nginx openssl prometheus systemd buildah mmdebstrap
DEB_ALL   := $(DEB_BUILD) $(DEB_TEST) $(DEB_TOOLS)

WARN    := -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes \
           -Wpointer-arith -Wformat=2 -Wundef -Wvla
CSTD    := -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE
OPT     ?= -O2 -g
ifeq ($(SAN),1)
  OPT   := -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all
  BUILD := build-san
else ifeq ($(TSAN),1)
  OPT   := -O1 -g -fno-omit-frame-pointer -fsanitize=thread
  BUILD := build-tsan
else
  BUILD := build
endif
PKG_CFLAGS = $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
# GSL is linked statically (libgsl-dev ships libgsl.a): loading the shared
# library and its relocations is 2 of the 3.5 ms a CLI run spends beyond the
# process itself, which is most of a small request's cost.
PKG_LIBS   = $(shell pkg-config --libs libcjson libmicrohttpd 2>/dev/null)
GSL_LIBS   = -Wl,-Bstatic -lgsl -lgslcblas -Wl,-Bdynamic
CFLAGS  += $(CSTD) $(OPT) $(WARN) -DGM_VERSION='"$(VERSION)"' -I. $(PKG_CFLAGS)
LDLIBS  += $(GSL_LIBS) $(PKG_LIBS) -lm -lpthread
LDFLAGS += $(OPT)

CORE_SRC := $(wildcard core/*.c)
API_SRC  := $(wildcard api/*.c)
CLI_SRC  := $(wildcard cli/*.c)
SRV_SRC  := $(wildcard server/*.c)
UNIT_SRC := $(wildcard tests/unit/test_*.c)

CORE_OBJ := $(CORE_SRC:%.c=$(BUILD)/%.o)
API_OBJ  := $(API_SRC:%.c=$(BUILD)/%.o)
CLI_OBJ  := $(CLI_SRC:%.c=$(BUILD)/%.o)
SRV_OBJ  := $(SRV_SRC:%.c=$(BUILD)/%.o)
UNIT_BIN := $(UNIT_SRC:tests/unit/%.c=$(BUILD)/tests/%)

BINDIR   := $(if $(filter 1,$(SAN)),bin-san,$(if $(filter 1,$(TSAN)),bin-tsan,bin))

.PHONY: all test unit scripts deps deps-build run clean lint format install openapi
all: deps-check $(BINDIR)/granmix $(BINDIR)/granmixd

$(BUILD)/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -MMD -MP -c $< -o $@

# The simulation's event loop runs 10 % fewer instructions at -O3 (counted
# with callgrind; bench/DSMC.md), with the same numbers: no fast-math, so the
# floating-point operations are those of -O2.
$(BUILD)/core/dsmc.o: CFLAGS += $(if $(filter -O2,$(OPT)),-O3)

$(BUILD)/libgmcore.a: $(CORE_OBJ)
	@rm -f $@; ar rcs $@ $^
$(BUILD)/libgmapi.a: $(API_OBJ)
	@rm -f $@; ar rcs $@ $^

$(BINDIR)/granmix: $(CLI_OBJ) $(BUILD)/libgmapi.a $(BUILD)/libgmcore.a
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) $^ -o $@ $(LDLIBS)
# The server library: everything of granmixd but its main(), with the
# dashboard's embedded files; the unit suites link it like the binary does.
$(BUILD)/libgmserver.a: $(filter-out $(BUILD)/server/main.o,$(SRV_OBJ)) $(BUILD)/web/assets.o
	@rm -f $@; ar rcs $@ $^
$(BINDIR)/granmixd: $(BUILD)/server/main.o $(BUILD)/libgmserver.a $(BUILD)/libgmapi.a \
                    $(BUILD)/libgmcore.a
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) $^ -o $@ $(LDLIBS)

# the suites' shared headers (fixtures, Monte-Carlo pair states) rebuild them too
$(BUILD)/tests/%: tests/unit/%.c $(wildcard tests/unit/*.h) $(BUILD)/libgmserver.a $(BUILD)/libgmapi.a \
                 $(BUILD)/libgmcore.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $< $(BUILD)/libgmserver.a $(BUILD)/libgmapi.a $(BUILD)/libgmcore.a -o $@ \
	  $(LDLIBS) -lcmocka -lquadmath

# Every unit suite, then every script suite (tests/scripts/*.sh, which get
# the binaries' folder in GM_BIN).  Each suite prints its own summary line.
test: deps all $(UNIT_BIN)
	@st=0; $(MAKE) --no-print-directory unit || st=1; \
	  $(MAKE) --no-print-directory scripts || st=1; \
	  $(MAKE) --no-print-directory reliability || st=1; exit $$st
unit: $(UNIT_BIN)
	@fail=0; for t in $(UNIT_BIN); do echo "== $$t"; $$t || fail=1; done; exit $$fail
scripts: $(BINDIR)/granmix $(BINDIR)/granmixd
	@fail=0; for s in tests/scripts/*.sh; do [ -f "$$s" ] || continue; echo "== $$s"; \
	  GM_BIN=$(CURDIR)/$(BINDIR) bash "$$s" || fail=1; done; exit $$fail

# make run PORT=8081 BIND=0.0.0.0: where granmixd listens.
PORT ?= 8080
BIND ?= 127.0.0.1
run: deps all
	@echo "granmixd on http://$(BIND):$(PORT) — try:"
	@echo "  curl -s localhost:$(PORT)/v1/example | curl -s -H 'Content-Type: application/json' -d @- localhost:$(PORT)/v1/msd"
	./$(BINDIR)/granmixd --bind $(BIND) --port $(PORT)

# Installs the Debian packages that are missing, when root; otherwise prints
# the command.  deps-check only warns, so that `make` alone never installs.
# A package counts as present when dpkg has it or a command of its name is on
# PATH (a node from elsewhere satisfies npm).  Services that come with a
# package (nginx, prometheus) are not started: a policy-rc.d refuses it for
# the time of the install, when there is none already.
deps:
	@missing=""; for p in $(DEB_ALL); do dpkg -s $$p >/dev/null 2>&1 || \
	  command -v $$(case $$p in prometheus) echo promtool;; systemd) echo systemd-analyze;; *) echo $$p;; esac) >/dev/null 2>&1 || \
	  missing="$$missing $$p"; done; \
	if [ -z "$$missing" ]; then exit 0; fi; \
	if [ "$$(id -u)" = 0 ]; then \
	  echo "installing:$$missing"; rc=/usr/sbin/policy-rc.d; own=; \
	  if [ ! -e $$rc ]; then printf '#!/bin/sh\nexit 101\n' >$$rc && chmod 755 $$rc && own=1; fi; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
	    -o DPkg::Lock::Timeout=600 --no-install-recommends $$missing; st=$$?; \
	  [ -z "$$own" ] || rm -f $$rc; exit $$st; \
	else echo "missing packages; run: sudo apt-get install$$missing"; exit 1; fi
# Only what building needs (the container's build stage): no test tools.
deps-build:
	@$(MAKE) --no-print-directory deps DEB_ALL="$(DEB_BUILD)"
deps-check:
	@pkg-config --exists $(PKGS) || { echo "build dependencies missing: run 'make deps'"; exit 1; }

# Refreshes the computed examples in api/openapi.json from the CLI.  The
# document itself is embedded into granmixd at build time, with the
# dashboard's files (web/embed.c, build/web/assets.c).
openapi: $(BINDIR)/granmix
	python3 api/openapi_examples.py $(BINDIR) api/openapi.json

# Every C file of the project: the layers, the tools, the tests, the benchmarks.
C_ALL := $(sort $(wildcard core/*.[ch] api/*.[ch] cli/*.[ch] server/*.[ch] web/*.[ch] mpi/*.[ch] tools/*.c \
           bench/*.[ch] tests/unit/*.[ch] tests/fuzz/*.[ch]))
format:
	clang-format -i $(C_ALL)
# The layering (tests/lint/check_layers.py: who may include whom, no include
# cycle), the format, then cppcheck over the same files (cppcheck cannot
# read __float128 literals such as 1.5Q: test_cooling_quad.c, whose
# reference constants need them, is the one file it skips).
lint:
	python3 tests/lint/check_layers.py
	clang-format --dry-run --Werror $(C_ALL)
	cppcheck --quiet --error-exitcode=1 --enable=warning,performance,portability \
	  --suppress=missingIncludeSystem -I. $(filter-out tests/unit/test_cooling_quad.c,$(C_ALL))

install: all
	install -d $(DESTDIR)$(PREFIX)/bin
	install -m 755 bin/granmix bin/granmixd $(DESTDIR)$(PREFIX)/bin/

clean:
	rm -rf build build-san build-tsan bin bin-san bin-tsan

# ---- dashboard, sweeps, figures, browser tests -------------------------------
# The dashboard's files (web/) are compiled into granmixd (web/embed.c writes
# the table, web/assets.h is its interface).  `make figures` redraws the
# paper's Figs. 1-4 from the CLI (docs/figures/, gnuplot).  The browser test
# (tests/scripts/test_dashboard.sh) needs Debian's chromium, which `make test`
# installs, and playwright-core from tests/browser/package-lock.json, which
# the test installs itself with npm ci.
DEB_WEB   := chromium
DEB_FIG   := gnuplot-nox
WEB_FILES := web/index.html $(sort $(wildcard web/*.js web/*.css web/*.svg web/vendor/*.js web/vendor/*.css \
             web/vendor/*.txt))

$(BUILD)/tools/embed: web/embed.c
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -O2 $(WARN) $< -o $@
$(BUILD)/web/assets.c: $(BUILD)/tools/embed $(WEB_FILES) api/openapi.json
	@mkdir -p $(dir $@)
	$(BUILD)/tools/embed $@ $(WEB_FILES) /openapi.json=api/openapi.json
$(BUILD)/web/assets.o: $(BUILD)/web/assets.c web/assets.h
	$(CC) $(CFLAGS) -c $< -o $@
$(BUILD)/server/routes.o $(BUILD)/server/static.o $(BUILD)/server/http.o: web/assets.h

.PHONY: deps-web figures screenshot
test: deps-web
deps-web: deps
	@$(MAKE) --no-print-directory deps DEB_ALL="$(DEB_WEB)"
screenshot: all deps-web
	GM_BIN=$(CURDIR)/$(BINDIR) GM_SCREENSHOT=docs/dashboard.png bash tests/scripts/test_dashboard.sh
figures: all
	@$(MAKE) --no-print-directory deps DEB_ALL="$(DEB_FIG)"
	bash docs/figures/make_figures.sh $(BINDIR)
# ---- end of dashboard, sweeps, figures, browser tests ------------------------

# ---- benchmarks (bench/) -----------------------------------------------------
# make bench: builds the harness bench/bench.c against the two libraries and
# runs bench/run.sh (under 5 minutes), which times every path, runs the Python
# peer (bench/peer/), and rewrites bench/RESULTS.md and bench/*.svg.
# gnuplot draws the plots; the peer needs Debian's python3-numpy/-scipy, its
# served form (bench/served.sh) python3-fastapi/-uvicorn, and wrk drives both.
DEB_BENCH := gnuplot-nox python3-numpy python3-scipy python3-fastapi python3-uvicorn wrk
.PHONY: bench
$(BUILD)/bench/bench: bench/bench.c $(BUILD)/libgmapi.a $(BUILD)/libgmcore.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $< $(BUILD)/libgmapi.a $(BUILD)/libgmcore.a -o $@ $(LDLIBS)
bench: all $(BUILD)/bench/bench $(BUILD)/bench/dsmc_bench
	@$(MAKE) --no-print-directory deps DEB_ALL="$(DEB_BENCH)"
	bash bench/run.sh $(BUILD)/bench/bench $(BINDIR)
	@$(MAKE) --no-print-directory deps-mpi mpi
	bash bench/dsmc.sh $(BUILD)/bench/dsmc_bench $(BINDIR)
# make bench-dsmc: only the simulation's speed and scaling (bench/DSMC.md)
.PHONY: bench-dsmc
bench-dsmc: all $(BUILD)/bench/dsmc_bench
	@$(MAKE) --no-print-directory deps-mpi mpi
	bash bench/dsmc.sh $(BUILD)/bench/dsmc_bench $(BINDIR)
$(BUILD)/bench/dsmc_bench: bench/dsmc_bench.c $(BUILD)/libgmapi.a $(BUILD)/libgmcore.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $< $(BUILD)/libgmapi.a $(BUILD)/libgmcore.a -o $@ $(LDLIBS)
# make bench-metrics: what the /metrics counters cost a request (bench/metrics_bench.c).
.PHONY: bench-metrics
$(BUILD)/bench/metrics_bench: bench/metrics_bench.c $(BUILD)/server/metrics.o $(BUILD)/libgmapi.a \
                         $(BUILD)/libgmcore.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $^ -o $@ $(LDLIBS)
bench-metrics: $(BUILD)/bench/metrics_bench
	$(BUILD)/bench/metrics_bench
# make bench-model: what meta.model (the calibration map's estimate) costs
# beside the whole answer (bench/model_cost.c; a few seconds).
.PHONY: bench-model
$(BUILD)/bench/model_cost: bench/model_cost.c $(BUILD)/libgmapi.a $(BUILD)/libgmcore.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $< $(BUILD)/libgmapi.a $(BUILD)/libgmcore.a -o $@ $(LDLIBS)
bench-model: $(BUILD)/bench/model_cost
	$(BUILD)/bench/model_cost
# make bench-extended: what "model": "extended" costs beside the paper's
# model per HCS answer (bench/extended_cost.c; a few seconds).
.PHONY: bench-extended
$(BUILD)/bench/extended_cost: bench/extended_cost.c $(BUILD)/libgmcore.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $< $(BUILD)/libgmcore.a -o $@ $(LDLIBS)
bench-extended: $(BUILD)/bench/extended_cost
	$(BUILD)/bench/extended_cost
# make bench-tracer: speed against error of the extended model's tracer solve
# (bench/tracer_cost.c, docs/theory.md 6.11; about two minutes).
.PHONY: bench-tracer
$(BUILD)/bench/tracer_cost: bench/tracer_cost.c $(BUILD)/libgmcore.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $< $(BUILD)/libgmcore.a -o $@ $(LDLIBS)
bench-tracer: $(BUILD)/bench/tracer_cost
	$(BUILD)/bench/tracer_cost
# make bench-kinetic: speed against error of the extended model's kinetic
# iterate (bench/kinetic_cost.c, docs/theory.md 6.12; about two minutes).
.PHONY: bench-kinetic
$(BUILD)/bench/kinetic_cost: bench/kinetic_cost.c $(BUILD)/libgmcore.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $< $(BUILD)/libgmcore.a -o $@ $(LDLIBS)
bench-kinetic: $(BUILD)/bench/kinetic_cost
	$(BUILD)/bench/kinetic_cost
# make cumulant-check: the temperature balances of the cumulant theory fed
# the simulated cumulants of docs/validation.md (t = 1e4: Fig. 1, Fig. 2 at
# beta = -0.5, Fig. 2 at beta = 0.9) instead of their own, beside the
# paper's temperatures (tools/hcs_given_cumulants.c; docs/theory.md 6.8).
.PHONY: cumulant-check
$(BUILD)/tools/hcs_given_cumulants: tools/hcs_given_cumulants.c $(BUILD)/libgmcore.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $< $(BUILD)/libgmcore.a -o $@ $(LDLIBS)
cumulant-check: $(BUILD)/tools/hcs_given_cumulants
	$(BUILD)/tools/hcs_given_cumulants 0.5 0.5 \
	  "1,1,0.001,0.1864,0.9629,0.1789;100,4.641588833612779,0.001,0.06813,0.3119,0.08597;500,7.937005259840998,0.001,0.06207,0.2701,0.09935"
	$(BUILD)/tools/hcs_given_cumulants 0.5 -0.5 \
	  "1,1,0.001,0.04935,2.316,0.2967;100,4.641588833612779,0.001,0.04899,0.6656,0.08883;500,7.937005259840998,0.001,0.1244,0.7792,0.2053"
	$(BUILD)/tools/hcs_given_cumulants 0.5 0.9 \
	  "1,1,0.001,0.1846,0.2148,0.04531;100,4.641588833612779,0.001,0.07028,0.07895,0.01252;500,7.937005259840998,0.001,0.03684,0.05662,0.01619"
# make superstat-check: the HCS as a mixture of Maxwellians (core/superstat.h,
# docs/theory.md 6.9) on Fig. 1, Fig. 2 at beta = -0.5 and at 0.9, then on
# every mixture of the calibration map against the served extended model.
.PHONY: superstat-check
$(BUILD)/tools/superstat_hcs: tools/superstat_hcs.c $(BUILD)/libgmcore.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $< $(BUILD)/libgmcore.a -o $@ $(LDLIBS)
SUPERSTAT_FIG1 := 1,1,0.001,0.4;100,4.641588833612779,0.001,0.4;500,7.937005259840998,0.001,0.4
superstat-check: $(BUILD)/tools/superstat_hcs
	$(BUILD)/tools/superstat_hcs 0.5 0.5 "$(SUPERSTAT_FIG1)"
	$(BUILD)/tools/superstat_hcs 0.5 -0.5 "$(SUPERSTAT_FIG1)"
	$(BUILD)/tools/superstat_hcs 0.5 0.9 "$(SUPERSTAT_FIG1)"
	python3 tools/superstat_map.py $(BUILD)/tools/superstat_hcs data/calibration/map.jsonl \
	  data/calibration/map_deviations.json
# make test compiles every benchmark and check program, so that none falls
# behind an interface it calls without a red test saying so.
AUX_PROGS := $(BUILD)/bench/bench $(BUILD)/bench/dsmc_bench $(BUILD)/bench/metrics_bench \
             $(BUILD)/bench/model_cost $(BUILD)/bench/extended_cost $(BUILD)/bench/tracer_cost \
             $(BUILD)/bench/kinetic_cost \
             $(BUILD)/tools/hcs_given_cumulants $(BUILD)/tools/superstat_hcs
test: $(AUX_PROGS)
# ---- end of benchmarks ----------------------------------------------------------

# ---- simulation (core/dsmc.c) -----------------------------------------
# make validation: runs bin/granmix simulate beside the theory on the paper's
# mixtures and on hard cases (tools/validation.py, about a minute on 2 cores)
# and rewrites docs/validation.md.
.PHONY: validation
validation: $(BINDIR)/granmix
	python3 tools/validation.py $(BINDIR) docs/validation.md

# make validation-map: the calibration campaign behind meta.model (seeded
# DSMC runs over mixtures, tools/calibration_campaign.py: 640 map points and
# eleven sets of 60 held out, 12000 particles x 6 replicas each after a
# warm-up of 300 collisions per host particle, about 1670 CPU seconds in all),
# then the map compiled into core/calibration_table.c
# (tools/calibration_build.py) and the OpenAPI examples refreshed (they show
# meta.model).  CAMPAIGN_FRESH=1 reruns every simulation instead of resuming
# the committed data.
CAL_DIR := data/calibration
.PHONY: validation-map
validation-map: $(BINDIR)/granmix
	@if [ "$(CAMPAIGN_FRESH)" = 1 ]; then \
	  rm -f $(CAL_DIR)/map.jsonl $(CAL_DIR)/heldout*.jsonl; fi
	python3 tools/calibration_campaign.py $(BINDIR) $(CAL_DIR)/map.jsonl --points 640 --seed 1 \
	  --particles 12000 --replicas 6 --warmup 300
	python3 tools/calibration_campaign.py $(BINDIR) $(CAL_DIR)/heldout.jsonl --points 60 --seed 2 \
	  --particles 12000 --replicas 6 --warmup 300
	python3 tools/calibration_campaign.py $(BINDIR) $(CAL_DIR)/heldout_seed3.jsonl --points 60 \
	  --seed 3 --particles 12000 --replicas 6 --warmup 300
	for s in 4 5 6 7 8 9 10 11 12; do python3 tools/calibration_campaign.py $(BINDIR) \
	  $(CAL_DIR)/heldout_seed$$s.jsonl --points 60 --seed $$s --particles 12000 --replicas 6 \
	  --warmup 300 || exit 1; done
	python3 tools/calibration_build.py $(BINDIR) $(CAL_DIR)/map.jsonl core/calibration_table.c \
	  $(CAL_DIR)/map_deviations.json
	$(MAKE) --no-print-directory all openapi
	$(MAKE) --no-print-directory all  # relink the server around the refreshed api/openapi.c
	bash tests/scripts/test_calibration.sh | tail -n 3
# ---- end of simulation ----------------------------------------------------------

# ---- reliability: fuzzing, sanitizers, valgrind, load, hostile clients ------------
# make fuzz              the libFuzzer targets (clang, ASan + UBSan; tests/fuzz/):
#                        fuzz_api for FUZZ_SECONDS (default 600), fuzz_json and
#                        fuzz_head (the HTTP request head, raw bytes) a quarter each, from the seed corpus tests/fuzz/corpus and
#                        what earlier runs found (build-fuzz/corpus); a crash stops it
#                        and leaves its input in build-fuzz/crashes/ (copy it to
#                        tests/fuzz/regressions/api|json/ once fixed)
# make fuzz-smoke        the same for FUZZ_SMOKE_SECONDS (default 45, json 15)
# make fuzz-regressions  every file of tests/fuzz/regressions/ and of the corpus, once
# make fuzz-corpus       rewrites tests/fuzz/corpus from the suites' requests
# make san-test          unit and script suites built with SAN=1 (build-san/, bin-san/)
# make tsan-test         ThreadSanitizer (TSAN=1: build-tsan/, bin-tsan/): the unit suites
#                        with threads and granmixd through SIGTERM under kept-alive
#                        clients (about 40 s with its build on 2 cores)
# make valgrind          memcheck, no errors and no leaks: the unit suites (but
#                        test_numwriter and test_json_number: pure arithmetic,
#                        minutes under memcheck), the CLI
#                        on every tests/cases request, the fuzz corpus replayed, and
#                        granmixd serving requests until SIGTERM
# make soak              wrk at saturation for SOAK_SECONDS (default 120), mixed requests;
#                        writes the "Soak" section of bench/RESULTS.md
# make test runs fuzz-regressions, fuzz-smoke, san-test and valgrind after the other
# suites (the reliability target); tests/scripts/test_hostile.sh, test_mutations.sh
# and test_shutdown_load.sh are script suites like the others.
DEB_REL        := clang libclang-rt-14-dev valgrind wrk
FUZZ_CC        ?= clang
FUZZ_BUILD     := build-fuzz
FUZZ_SAN       := -fsanitize=address,undefined -fno-sanitize-recover=all
# clang also flags the vsnprintf wrappers, which gcc's format attribute covers.
FUZZ_CFLAGS    := $(CSTD) -O1 -g -fno-omit-frame-pointer $(FUZZ_SAN) $(WARN) \
                  -Wno-format-nonliteral -DGM_VERSION='"$(VERSION)"' -I. $(PKG_CFLAGS)
FUZZ_SECONDS   ?= 600
FUZZ_JSON_SECONDS ?= $(shell echo $$(( $(FUZZ_SECONDS) / 4 + 1 )))
FUZZ_SMOKE_SECONDS ?= 45
FUZZ_SMOKE_JSON_SECONDS ?= 15
FUZZ_OPTS      := -timeout=10 -rss_limit_mb=2048 -max_len=16384 -print_final_stats=1
FUZZ_LIB_OBJ   := $(CORE_SRC:%.c=$(FUZZ_BUILD)/%.o) $(API_SRC:%.c=$(FUZZ_BUILD)/%.o)
FUZZ_TARGETS   := api json head
# fuzz_head: the request head's checks (server/), over raw bytes
FUZZ_HEAD_OBJ  := $(addprefix $(FUZZ_BUILD)/server/,headers.o hosts.o auth.o routes.o cors.o \
                  reqid.o list.o) $(FUZZ_BUILD)/web/assets.o
SOAK_SECONDS   ?= 120
VALGRIND       := valgrind -q --error-exitcode=99 --leak-check=full \
                  --errors-for-leak-kinds=definite,indirect,possible \
                  --show-leak-kinds=definite,indirect,possible
VG_UNIT        := $(filter-out $(BUILD)/tests/test_numwriter $(BUILD)/tests/test_json_number,$(UNIT_BIN))

.PHONY: reliability deps-rel fuzz fuzz-smoke fuzz-regressions fuzz-corpus fuzz-build \
        san-test tsan-test valgrind soak
deps-rel:
	@$(MAKE) --no-print-directory deps DEB_ALL="$(DEB_REL)"

# Everything in the libraries instrumented for coverage (fuzzer-no-link).
.SECONDARY: $(FUZZ_LIB_OBJ)
$(FUZZ_BUILD)/%.o: %.c
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link -MMD -MP -c $< -o $@
$(FUZZ_BUILD)/fuzz_head: tests/fuzz/fuzz_head.c $(FUZZ_HEAD_OBJ) $(FUZZ_LIB_OBJ)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer $^ -o $@ $(LDLIBS)
$(FUZZ_BUILD)/web/assets.o: $(BUILD)/web/assets.c web/assets.h
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -c $< -o $@
$(FUZZ_BUILD)/fuzz_%: tests/fuzz/fuzz_%.c $(FUZZ_LIB_OBJ)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer $^ -o $@ $(LDLIBS)
# The same targets as plain programs (tests/fuzz/replay.c), with the main
# build's compiler and flags: SAN=1 gives ASan + UBSan, the default valgrind.
$(BUILD)/tests/replay_%: tests/fuzz/fuzz_%.c tests/fuzz/replay.c $(BUILD)/libgmapi.a \
                         $(BUILD)/libgmcore.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $^ -o $@ $(LDLIBS)
fuzz-build: deps-rel $(FUZZ_TARGETS:%=$(FUZZ_BUILD)/fuzz_%)

# fuzz_run TARGET SECONDS DIR: one libFuzzer run from the seeds and what
# DIR holds; new inputs go to DIR, crashes to build-fuzz/crashes/.  make
# fuzz keeps its finds in build-fuzz/corpus/ from run to run; the smoke
# starts from the seeds alone (a grown corpus would take its minute to load).
define fuzz_run
	@mkdir -p $(3) $(FUZZ_BUILD)/crashes
	@echo "== fuzz_$(1) for $(2) s"
	$(FUZZ_BUILD)/fuzz_$(1) $(FUZZ_OPTS) -dict=tests/fuzz/$(if $(filter head,$(1)),head,api).dict \
	  -max_total_time=$(2) \
	  -artifact_prefix=$(FUZZ_BUILD)/crashes/$(1)- $(3) tests/fuzz/corpus/$(1) \
	  2>$(FUZZ_BUILD)/fuzz_$(1).log || { tail -n 60 $(FUZZ_BUILD)/fuzz_$(1).log; exit 1; }
	@grep -E '^stat::number_of_executed_units|^Done [0-9]+ runs' $(FUZZ_BUILD)/fuzz_$(1).log
endef
fuzz: fuzz-build
	$(call fuzz_run,api,$(FUZZ_SECONDS),$(FUZZ_BUILD)/corpus/api)
	$(call fuzz_run,json,$(FUZZ_JSON_SECONDS),$(FUZZ_BUILD)/corpus/json)
	$(call fuzz_run,head,$(FUZZ_JSON_SECONDS),$(FUZZ_BUILD)/corpus/head)
fuzz-smoke: fuzz-build
	@rm -rf $(FUZZ_BUILD)/smoke
	$(call fuzz_run,api,$(FUZZ_SMOKE_SECONDS),$(FUZZ_BUILD)/smoke/api)
	$(call fuzz_run,json,$(FUZZ_SMOKE_JSON_SECONDS),$(FUZZ_BUILD)/smoke/json)
	$(call fuzz_run,head,$(FUZZ_SMOKE_JSON_SECONDS),$(FUZZ_BUILD)/smoke/head)
# Each regression once (libFuzzer runs the files it is given), then the seeds.
fuzz-regressions: fuzz-build
	@for t in $(FUZZ_TARGETS); do \
	  set -- tests/fuzz/regressions/$$t/*; [ -f "$$1" ] || continue; \
	  echo "== fuzz_$$t: $$# regression(s)"; \
	  $(FUZZ_BUILD)/fuzz_$$t -runs=1 "$$@" >$(FUZZ_BUILD)/regress_$$t.log 2>&1 || \
	    { tail -n 40 $(FUZZ_BUILD)/regress_$$t.log; echo "fuzz_$$t: regression fails"; exit 1; }; \
	done
	@for t in $(FUZZ_TARGETS); do \
	  $(FUZZ_BUILD)/fuzz_$$t -runs=0 tests/fuzz/corpus/$$t >$(FUZZ_BUILD)/seeds_$$t.log 2>&1 || \
	    { tail -n 40 $(FUZZ_BUILD)/seeds_$$t.log; echo "fuzz_$$t: a seed fails"; exit 1; }; \
	  echo "fuzz_$$t: $$(ls tests/fuzz/corpus/$$t | wc -l) seeds pass"; \
	done
fuzz-corpus:
	python3 tests/fuzz/make_corpus.py tests/fuzz/corpus

san-test:
	@$(MAKE) --no-print-directory SAN=1 all $(UNIT_SRC:tests/unit/%.c=build-san/tests/%)
	@GM_COMPUTE_SECONDS=600 $(MAKE) --no-print-directory SAN=1 unit scripts
# ThreadSanitizer on what has threads: the server's unit suite (compute
# pool, guard), the simulation's (DSMC threads), and granmixd under
# kept-alive clients through SIGTERM (streams, pool, simulation threads).
TSAN_UNIT   := test_server test_guard test_dsmc
TSAN_SCRIPT := tests/scripts/test_shutdown_firing.sh tests/scripts/test_early.sh
tsan-test:
	@$(MAKE) --no-print-directory SAN= TSAN=1 all $(TSAN_UNIT:%=build-tsan/tests/%)
	@fail=0; for t in $(TSAN_UNIT); do echo "== build-tsan/tests/$$t"; \
	  TSAN_OPTIONS=halt_on_error=1 build-tsan/tests/$$t || fail=1; done; \
	  for s in $(TSAN_SCRIPT); do echo "== $$s (ThreadSanitizer)"; \
	  GM_BIN=$(CURDIR)/bin-tsan bash $$s || fail=1; done; exit $$fail

valgrind: deps-rel all $(VG_UNIT) $(BUILD)/tests/replay_api
	@echo "== valgrind memcheck: $(words $(VG_UNIT)) unit suites (2 at a time)"
	@printf '%s\n' $(VG_UNIT) | xargs -P 2 -I{} sh -c \
	  '$(VALGRIND) --log-file={}.vg {} >{}.vgout 2>&1 || { echo "valgrind: {} fails:"; \
	   tail -n 30 {}.vg {}.vgout; exit 255; }; echo "valgrind: {} clean"'
	@echo "== valgrind memcheck: granmix on every tests/cases request"
	@for f in tests/cases/*.json; do for ep in temperatures diffusion msd; do \
	  $(VALGRIND) $(BINDIR)/granmix $$ep $$f >/dev/null 2>$(BUILD)/tests/vg_cli.log || \
	    { echo "valgrind: granmix $$ep $$f"; cat $(BUILD)/tests/vg_cli.log; exit 1; }; \
	done; done; echo "valgrind: granmix clean on $$(ls tests/cases/*.json | wc -l) cases x 3 endpoints"
	@echo "== valgrind memcheck: the fuzz_api seed corpus replayed"
	@$(VALGRIND) $(BUILD)/tests/replay_api tests/fuzz/corpus/api tests/fuzz/regressions/api \
	  2>$(BUILD)/tests/vg_replay.log || { tail -n 40 $(BUILD)/tests/vg_replay.log; exit 1; }
	@echo "== valgrind memcheck: granmixd serving every endpoint, errors, mutants, limits"
	@bash tests/http/valgrind_server.sh $(BINDIR)

soak: deps-rel all
	bash tests/load/soak.sh $(BINDIR) $(SOAK_SECONDS)

# After the other suites: make test's last step.  valgrind needs the plain
# build; with SAN=1 the suites have just run under the sanitizers, so
# san-test is not repeated.
reliability:
	@$(MAKE) --no-print-directory SAN= fuzz-regressions fuzz-smoke valgrind
	$(if $(filter 1,$(SAN)),,@$(MAKE) --no-print-directory SAN= san-test)
	@$(MAKE) --no-print-directory SAN= TSAN= tsan-test
-include $(wildcard $(FUZZ_BUILD)/*/*.d)
# ---- end of reliability -----------------------------------------------------------

# ---- MPI and Slurm (mpi/, deploy/slurm/) -------------------------------------
# make mpi: bin/granmix-mpi, `granmix simulate` with the replicas spread over
# MPI ranks (Open MPI from Debian; the normal build does not need it).
# tests/scripts/test_mpi.sh and test_slurm.sh (a single-node Slurm started
# by the test) need both; `make test` installs them with the others.
DEB_MPI   := openmpi-bin libopenmpi-dev slurm-wlm munge
MPICC     ?= mpicc
.PHONY: mpi deps-mpi
test: deps-mpi
scripts: $(BINDIR)/granmix-mpi
deps-mpi: deps
	@$(MAKE) --no-print-directory deps DEB_ALL="$(DEB_MPI)"
mpi: deps-check $(BINDIR)/granmix-mpi
$(BINDIR)/granmix-mpi: mpi/granmix_mpi.c $(BUILD)/libgmapi.a $(BUILD)/libgmcore.a
	@mkdir -p $(dir $@)
	$(MPICC) $(CFLAGS) $^ -o $@ $(LDLIBS)
# ---- end of MPI and Slurm -------------------------------------------------------

-include $(wildcard $(BUILD)/*/*.d $(BUILD)/tests/*.d)
