# alvis build. `make` builds the libraries (libalvis, libalvis-platform) and the programs;
# `make test` runs every test suite (installing the Debian packages it needs first); see
# README.md for the rest.
.SUFFIXES:

PREFIX ?= /usr/local
DESTDIR ?=
BUILD ?= build
CC := cc
CXX := c++
OPT ?= -O2 -g
SAN ?=
WARN := -std=c99 -Wall -Wextra -Werror -Wpedantic -Wshadow -Wstrict-prototypes
DEPFLAGS = -MMD -MP

# Debian packages the build, the tests and make bench need (make deps installs the missing ones;
# gnuplot-nox draws the bench's Pareto plot).
DEB_PKGS := build-essential pkg-config libassimp-dev libembree-dev libcglm-dev \
  libavformat-dev libavcodec-dev libavutil-dev libswscale-dev libegl-dev libgles-dev \
  libegl1-mesa-dev libgl1-mesa-dri libosmesa6-dev libpng-dev libcjson-dev \
  libsdl2-dev xvfb xauth xdotool groff-base gnuplot-nox
VERSION := 0.1.0

# Two libraries; dependencies point down only (platform -> gles -> core):
#   libalvis           core/ + gles/, what an embedding app links. It needs the GLES 3.1 entry
#                      points, libm and pthread and nothing else (CORE_LIBS). Built static and
#                      shared (libalvis.so.0, exporting the public alvis_* only); the shared
#                      link is --no-undefined, so a gles/ call into EGL, libav, ... fails it.
#   libalvis-platform  platform/ but the programs' main files: the EGL contexts (OSMesa is
#                      dlopened by context.c for --backend osmesa, never linked), import,
#                      image/video I/O, the Embree reference. Static only.
# The programs, tests and data tools link both archives by path (they run from build/ with no
# LD_LIBRARY_PATH): ALVIS_AR then LIBS.
GLES_PKGS := glesv2 cglm
CORE_LIBS := -lGLESv2 -lm -lpthread
PLAT_PKGS := assimp libavformat libavcodec libavutil libswscale egl libpng libcjson
PLAT_LIBS = $(shell pkg-config --libs $(PLAT_PKGS)) -lembree3 -ldl
# osmesa: its header only (context.c's types and constants; the library is dlopened)
PKGS := $(PLAT_PKGS) $(GLES_PKGS) osmesa

# PIC for core/ and gles/: the same objects go into libalvis.a and libalvis.so (and an app may
# link the archive into its own shared object).
PIC := -fPIC
# core/ sees only its own headers and cglm: nothing else can be included from there.
CORE_CFLAGS = $(WARN) $(OPT) $(SAN) $(PIC) -Icore
# gles/ sees core, its own headers and GLES/cglm only (no EGL, libav, assimp headers).
GLES_CFLAGS = $(WARN) $(OPT) $(SAN) $(PIC) -Icore -Igles -I$(BUILD)/gen \
  $(shell pkg-config --cflags $(GLES_PKGS))
ALL_CFLAGS = $(WARN) $(OPT) $(SAN) -Icore -Igles -Iplatform -I$(BUILD)/gen \
  $(shell pkg-config --cflags $(PKGS))
LIBS = $(PLAT_LIBS) $(CORE_LIBS) $(SAN)

CORE_SRC := $(wildcard core/*.c)
GLES_SRC := $(wildcard gles/*.c)
PLAT_SRC := $(filter-out platform/main.c platform/player%,$(wildcard platform/*.c))
SHADERS := $(wildcard gles/shaders/*.glsl)
CORE_OBJ := $(CORE_SRC:%.c=$(BUILD)/%.o)
GLES_OBJ := $(GLES_SRC:%.c=$(BUILD)/%.o)
PLAT_OBJ := $(PLAT_SRC:%.c=$(BUILD)/%.o)
LIB := $(BUILD)/libalvis.a
SONAME := libalvis.so.0
SHLIB := $(BUILD)/libalvis.so.$(VERSION)
PLATLIB := $(BUILD)/libalvis-platform.a
ALVIS_AR := $(PLATLIB) $(LIB)
CORELIB := $(BUILD)/libalvis_core.a
BIN := $(BUILD)/alvis
# The kiosk player: an SDL2 app on the public API only (platform/player*.c).
PLAYER := $(BUILD)/alvis-play
PLAYER_OBJ := $(patsubst platform/%.c,$(BUILD)/player/%.o,$(wildcard platform/player*.c))
SDL_CFLAGS = $(shell pkg-config --cflags sdl2)
SDL_LIBS = $(shell pkg-config --libs sdl2)

# Test programs: one per tests/<suite>/test_*.c. unit tests link core only (no GPU, no I/O).
UNIT_TESTS := $(patsubst %.c,$(BUILD)/%,$(wildcard tests/unit/test_*.c))
OTHER_TESTS := $(patsubst %.c,$(BUILD)/%,$(wildcard tests/accuracy/test_*.c tests/gles/test_*.c tests/stress/test_*.c tests/platform/test_*.c tests/player/test_*.c))
# data/gltf_doc.c is no program: mkscene's glTF writer, linked into it
DATA_TOOLS := $(patsubst data/%.c,$(BUILD)/data/%,$(filter-out data/gltf_doc.c,$(wildcard data/*.c)))

.PHONY: all test bench demo deps install clean fuzz fuzz-build check-asan check-broken soak _all _test _demo _bench _install _fuzz
all: deps
	@$(MAKE) --no-print-directory _all
_all: $(LIB) $(SHLIB) $(PLATLIB) $(CORELIB) $(BIN) $(PLAYER) $(DATA_TOOLS)

$(BUILD)/core/%.o: core/%.c
	@mkdir -p $(@D)
	$(CC) $(CORE_CFLAGS) $(DEPFLAGS) -c $< -o $@
$(BUILD)/gles/%.o: gles/%.c $(BUILD)/gen/alvis_shaders.h
	@mkdir -p $(@D)
	$(CC) $(GLES_CFLAGS) $(DEPFLAGS) -c $< -o $@
$(BUILD)/platform/%.o: platform/%.c
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) $(DEPFLAGS) -c $< -o $@
$(BUILD)/gen/alvis_shaders.h: $(SHADERS) core/alvis_layout.h tools/embed_shaders.sh
	@mkdir -p $(@D)
	sh tools/embed_shaders.sh $@ core/alvis_layout.h $(SHADERS)

$(CORELIB): $(CORE_OBJ)
	@rm -f $@
	ar rcs $@ $^
$(LIB): $(CORE_OBJ) $(GLES_OBJ)
	@rm -f $@
	ar rcs $@ $^
# libalvis.so exports the public API (alvis_*) and nothing else: the internal helpers
# (alvis_<layer>__*, listed by name since ld lets a global wildcard win over a local one) and
# any other global symbol stay local, so they can neither collide with an app's nor become ABI.
$(BUILD)/libalvis.map: $(CORE_OBJ) $(GLES_OBJ)
	{ echo '{ global: alvis_*; local:'; nm -g --defined-only $^ | \
	  awk '$$3 ~ /^alvis_.*__/ { print "  " $$3 ";" }' | sort -u; echo '  *; };'; } > $@
# --no-undefined proves the NEEDED list complete (not with SAN: the runtimes resolve late).
$(SHLIB): $(CORE_OBJ) $(GLES_OBJ) $(BUILD)/libalvis.map
	$(CC) -shared -Wl,-soname,$(SONAME) -Wl,--version-script=$(BUILD)/libalvis.map -Wl,--as-needed \
	  $(if $(SAN),,-Wl,--no-undefined) $(CORE_OBJ) $(GLES_OBJ) -o $@ $(CORE_LIBS) $(SAN)
	ln -sf $(notdir $@) $(BUILD)/$(SONAME)
	ln -sf $(SONAME) $(BUILD)/libalvis.so
$(PLATLIB): $(PLAT_OBJ)
	@rm -f $@
	ar rcs $@ $^
$(BIN): $(BUILD)/platform/main.o $(ALVIS_AR)
	$(CC) $^ -o $@ $(LIBS)
$(BUILD)/player/%.o: platform/%.c
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) $(SDL_CFLAGS) $(DEPFLAGS) -c $< -o $@
$(PLAYER): $(PLAYER_OBJ) $(ALVIS_AR)
	$(CC) $^ -o $@ $(LIBS) $(SDL_LIBS)

# the GLES frame planner is GL-free: its unit test links gles/planner.c with core only
$(BUILD)/tests/unit/test_planner: tests/unit/test_planner.c gles/planner.c gles/planner.h tests/harness.h
	@mkdir -p $(@D)
	$(CC) $(CORE_CFLAGS) -Igles -Itests $< gles/planner.c -o $@ $(SAN)
# the memory plan is GL-free: its unit test links gles/memplan.c (and the GL-free desc checks
# of gles/validate.c it maps the filter mode with) with core only
$(BUILD)/tests/unit/test_memplan: tests/unit/test_memplan.c gles/memplan.c gles/memplan.h gles/validate.c gles/validate.h gles/alvis.h $(CORELIB) tests/harness.h
	@mkdir -p $(@D)
	$(CC) $(CORE_CFLAGS) -Igles -Itests $< gles/memplan.c gles/validate.c -o $@ $(CORELIB) -lm -lpthread $(SAN)
$(BUILD)/tests/unit/%: tests/unit/%.c $(CORELIB) tests/harness.h
	@mkdir -p $(@D)
	$(CC) $(CORE_CFLAGS) -Itests $(DEPFLAGS) $< -o $@ $(CORELIB) -lm $(SAN)
$(BUILD)/tests/%: tests/%.c $(ALVIS_AR) tests/harness.h
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -Itests $(DEPFLAGS) $< -o $@ $(ALVIS_AR) $(LIBS)
# Data generators may use both libraries (PNG and video writers).
$(BUILD)/data/%: data/%.c $(ALVIS_AR)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) $(DEPFLAGS) $< -o $@ $(ALVIS_AR) $(LIBS)
$(BUILD)/data/gltf_doc.o: data/gltf_doc.c
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) $(DEPFLAGS) -c $< -o $@
$(BUILD)/data/mkscene: data/mkscene.c $(BUILD)/data/gltf_doc.o $(ALVIS_AR)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) $(DEPFLAGS) $< $(BUILD)/data/gltf_doc.o -o $@ $(ALVIS_AR) $(LIBS)

test: deps
	@$(MAKE) --no-print-directory _test
# the install test checks packaging (NEEDED, pkg-config, static links), which a sanitizer build
# changes by design (libasan in NEEDED): check-asan leaves it out (INSTALL_TEST=)
INSTALL_TEST ?= tests/install/test_install.sh
_test: _all $(UNIT_TESTS) $(OTHER_TESTS) $(BUILD)/tests/stress/soak
	@ALVIS_BUILD=$(BUILD) sh tests/run.sh $(BUILD) $(CORE_OBJ) -- $(UNIT_TESTS) $(OTHER_TESTS) \
	  $(INSTALL_TEST)

demo: deps
	@$(MAKE) --no-print-directory _demo
_demo: _all
	@sh data/demo.sh $(BUILD)

# Long-run soak of the video demo (2000 frames; tests/stress/soak.c), not part of make test.
soak: deps
	@$(MAKE) --no-print-directory _all $(BUILD)/tests/stress/soak
	$(BUILD)/tests/stress/soak $(SOAK_ARGS)

bench: deps
	@$(MAKE) --no-print-directory _bench
_bench: _all $(BUILD)/tests/bench/bench $(BUILD)/tests/bench/bench_motion \
  $(BUILD)/tests/bench/measure_frame_stalls $(BUILD)/tests/bench/bench_memory \
  $(BUILD)/tests/bench/bench_multires $(BUILD)/tests/bench/bench_coarse
	@sh tests/bench/run.sh $(BUILD)

# LeakSanitizer: tests/lsan.supp lists third-party leaks only (never alvis code).
LSAN_ENV = LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0
# Mesa's EGL unloads its DRI driver at eglTerminate, and the driver's still-reachable state then
# shows as leaks from an "<unknown module>" no suppression can name: preloading the driver keeps
# it mapped to the end (ASan's link-order check is off for that preload only).
MESA_DRI ?= $(firstword $(wildcard /usr/lib/x86_64-linux-gnu/dri/swrast_dri.so))
ASAN_ENV = $(LSAN_ENV) $(if $(MESA_DRI),LD_PRELOAD=$(MESA_DRI) ASAN_OPTIONS=verify_asan_link_order=0)
check-asan: deps
	@$(ASAN_ENV) $(MAKE) --no-print-directory BUILD=build/asan OPT="-O1 -g -fno-omit-frame-pointer" \
	  SAN="-fsanitize=address,undefined -fno-sanitize-recover=undefined" INSTALL_TEST= _test

# The accuracy tests must be able to fail: a build whose gather adds no light
# (-DALVIS_TEST_ZERO_GATHER, gles/pass_gather.c) must fail every one of these suites (tests/run.sh
# --expect-fail; GL required, so a missing context cannot pass for a caught failure).
BROKEN_TESTS := tests/stress/test_stress tests/stress/test_stress_osmesa tests/gles/test_gles \
  tests/gles/test_osmesa tests/gles/test_vpl_budget tests/gles/test_multires_gles
check-broken:
	@$(MAKE) --no-print-directory BUILD=build/broken OPT="-O2 -g -DALVIS_TEST_ZERO_GATHER" \
	  $(BROKEN_TESTS:%=build/broken/%)
	@ALVIS_REQUIRE_GL=1 sh tests/run.sh --expect-fail build/broken -- $(BROKEN_TESTS:%=build/broken/%)

# libFuzzer harnesses tests/fuzz/fuzz_*.c (clang): the library is rebuilt with coverage and
# ASan+UBSan under build/fuzz/obj; each harness runs FUZZ_SECONDS on its corpus
# (build/fuzz/corpus/<name>, seeded from tests/fuzz/corpus/<name>). Crashes land in build/fuzz/.
FUZZ_SECONDS ?= 60
FUZZ_MAX_LEN ?= 16384
FUZZ_CC ?= clang
FUZZ_SAN := -fsanitize=address,undefined -fno-sanitize-recover=undefined
FUZZ_HARNESSES := $(patsubst tests/fuzz/%.c,$(BUILD)/fuzz/%,$(wildcard tests/fuzz/fuzz_*.c))
fuzz: deps
	@$(MAKE) --no-print-directory _fuzz
_fuzz: fuzz-build
	@cd $(BUILD)/fuzz && for h in $(notdir $(FUZZ_HARNESSES)); do \
	  mkdir -p corpus/$$h; echo "fuzz: $$h for $(FUZZ_SECONDS) s"; \
	  $(LSAN_ENV) ./$$h -max_total_time=$(FUZZ_SECONDS) \
	    -max_len=$(FUZZ_MAX_LEN) -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
	    corpus/$$h $(CURDIR)/tests/fuzz/corpus/$$h > $$h.log 2>&1; \
	  grep -E 'stat::number_of_executed_units|ERROR|SUMMARY' $$h.log; done; \
	  if ls crash-* leak-* timeout-* oom-* 2>/dev/null; then echo "fuzz: findings above"; exit 1; fi
fuzz-build:
	@$(MAKE) --no-print-directory BUILD=$(BUILD)/fuzz/obj CC=$(FUZZ_CC) OPT="-O1 -g" \
	  SAN="-fsanitize=fuzzer-no-link $(FUZZ_SAN)" $(BUILD)/fuzz/obj/libalvis.a \
	  $(BUILD)/fuzz/obj/libalvis-platform.a
	@$(MAKE) --no-print-directory $(FUZZ_HARNESSES)
FUZZ_AR := $(BUILD)/fuzz/obj/libalvis-platform.a $(BUILD)/fuzz/obj/libalvis.a
$(BUILD)/fuzz/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_common.h $(FUZZ_AR)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(WARN) -Wno-pedantic -O1 -g -fsanitize=fuzzer $(FUZZ_SAN) -Icore -Igles -Iplatform \
	  $< -o $@ $(FUZZ_AR) $(PLAT_LIBS) $(CORE_LIBS)

deps:
	@missing=$$(for p in $(DEB_PKGS); do \
	  dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'ok installed' || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ]; then \
	    echo "make deps: installing $$missing"; \
	    apt-get update -q >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -q \
	      --no-install-recommends $$missing >/dev/null || exit 1; \
	  else echo "make deps: missing packages; run: sudo apt-get install $$missing"; exit 1; fi; \
	fi

# Installs libalvis (static, and shared with its soname links), libalvis-platform (static), the
# public headers (core/*.h, gles/alvis.h, the platform helpers an embedder uses), alvis.pc and
# alvis-platform.pc, both programs and their man pages. `_install` skips the apt check
# (tests/install stages it into $(BUILD)/stage).
PUBLIC_HEADERS := $(wildcard core/*.h) gles/alvis.h \
  $(filter-out platform/alvis_cmd.h platform/alvis_av.h,$(wildcard platform/alvis_*.h))
PCDIR = $(DESTDIR)$(PREFIX)/lib/pkgconfig
PC_SED = sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@VERSION@|$(VERSION)|' -e 's|@CORE_LIBS@|$(CORE_LIBS)|' \
  -e 's|@PLAT_PKGS@|$(PLAT_PKGS)|' -e 's|@PLAT_LIBS@|$(PLAT_LIBS)|'
install: all
	@$(MAKE) --no-print-directory _install
_install: _all
	mkdir -p $(PCDIR) $(DESTDIR)$(PREFIX)/include/alvis \
	  $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/share/man/man1
	cp $(LIB) $(SHLIB) $(PLATLIB) $(DESTDIR)$(PREFIX)/lib/
	ln -sf $(notdir $(SHLIB)) $(DESTDIR)$(PREFIX)/lib/$(SONAME)
	ln -sf $(SONAME) $(DESTDIR)$(PREFIX)/lib/libalvis.so
	cp $(PUBLIC_HEADERS) $(DESTDIR)$(PREFIX)/include/alvis/
	cp $(BIN) $(PLAYER) $(DESTDIR)$(PREFIX)/bin/
	cp doc/alvis.1 doc/alvis-play.1 $(DESTDIR)$(PREFIX)/share/man/man1/
	$(PC_SED) alvis.pc.in > $(PCDIR)/alvis.pc
	$(PC_SED) alvis-platform.pc.in > $(PCDIR)/alvis-platform.pc

clean:
	rm -rf $(BUILD) out

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
