# fluid - perfect and real fluids, simulated and filmed.
#
# One non-recursive GNU Makefile.  Objects go to build/ (or build-san/ for the
# sanitizer build), header dependencies come from -MMD -MP, library flags from
# pkg-config.  `make deps` checks (and as root installs) the Debian packages;
# every target that compiles depends on it.
#
#   make                 build build/fluid
#   make run [SCENE=scenes/x.scene] [ARGS="--set tank.side=2"]
#   make study [STUDY=viscosity]   a parameter study of scenes/studies/
#   make test            unit tests, then again under ASan+UBSan
#   make bench           performance figures
#   make verify          verification cases against analytic flows
#   make hdr-check       each public header compiles on its own
#   make fuzz [FUZZ_SECONDS=60]  libFuzzer on the scene loader (needs clang)
#   make format          clang-format the sources
#   make install         install (PREFIX=/usr/local, DESTDIR, BINDIR, DATADIR, MANDIR, DOCDIR)
#   make uninstall       remove every installed file
#   make clean

SCENE  ?= scenes/water_tower.scene
ARGS   ?=
BUILD  ?= build
SANITIZE ?=

# GNU installation directories; DESTDIR stages an install.
PREFIX      ?= /usr/local
prefix      ?= $(PREFIX)
exec_prefix ?= $(prefix)
BINDIR      ?= $(exec_prefix)/bin
DATAROOTDIR ?= $(prefix)/share
DATADIR     ?= $(DATAROOTDIR)
MANDIR      ?= $(DATAROOTDIR)/man
DOCDIR      ?= $(DATAROOTDIR)/doc/fluid
INSTALL     ?= install

CC     ?= cc
PKGS   := gsl libpng inih libcjson cairo zlib
# The GL back-ends: OSMesa and/or EGL (Mesa 25.1 dropped OSMesa), whichever
# pkg-config finds; FLUID_GL=egl|osmesa picks one at run time.
GL_PKGS = $(shell for p in osmesa egl; do pkg-config --exists $$p 2>/dev/null && printf '%s ' $$p; done)
GL_DEFS = $(if $(filter osmesa,$(GL_PKGS)),-DFLUID_HAVE_OSMESA=1,-DFLUID_HAVE_OSMESA=0) \
          $(if $(filter egl,$(GL_PKGS)),-DFLUID_HAVE_EGL=1,-DFLUID_HAVE_EGL=0)
WARN   := -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes \
          -Wwrite-strings -Wundef -Wpointer-arith -Wcast-qual -Wvla
OPT    ?= -O3 -fno-math-errno
CFLAGS_ALL = -std=c11 -D_DEFAULT_SOURCE $(OPT) -g $(WARN) -fopenmp -Iinclude \
             $(PKG_CFLAGS) $(CFLAGS)
LDLIBS_ALL = $(PKG_LIBS) -fopenmp -lm $(LDLIBS)

ifneq ($(SANITIZE),)
BUILD  := build-san
CFLAGS_ALL += -fsanitize=$(SANITIZE) -fno-omit-frame-pointer -fno-sanitize-recover=all
LDLIBS_ALL += -fsanitize=$(SANITIZE)
endif

# pkg-config is asked only after `deps` has run (it may be what installs it).
PKG_CFLAGS = $(shell pkg-config --cflags $(PKGS) $(GL_PKGS) 2>/dev/null) $(GL_DEFS)
PKG_LIBS   = $(shell pkg-config --libs $(PKGS) $(GL_PKGS) 2>/dev/null)
TEST_LIBS  = $(shell pkg-config --libs cmocka 2>/dev/null)

LIB_SRC  := $(filter-out src/main.c,$(wildcard src/*.c))
LIB_OBJ  := $(LIB_SRC:src/%.c=$(BUILD)/%.o)
MAIN_OBJ := $(BUILD)/main.o
TEST_NAMES := $(patsubst tests/%.c,%,$(filter tests/test_%.c,$(wildcard tests/*.c)))
TESTS    := $(addprefix $(BUILD)/tests/,$(TEST_NAMES))
HDRS     := $(wildcard include/fluid/*.h)

DEPS_STAMP := .deps-ok

.SECONDARY:
.PHONY: all deps run study test test-build test-plain bench verify hdr-check format clean \
        install uninstall man fuzz
all: $(BUILD)/fluid $(BUILD)/fluid.1

# The stamp records a successful check; it is refreshed when the script changes.
deps: $(DEPS_STAMP)
$(DEPS_STAMP): scripts/deps.sh
	@sh scripts/deps.sh
	@touch $@

$(BUILD)/fluid: $(MAIN_OBJ) $(BUILD)/libfluid.a | $(DEPS_STAMP)
	$(CC) -o $@ $^ $(LDLIBS_ALL)

# The binary's last resort for its data when it is neither next to a share
# folder nor in its checkout (see include/fluid/datadir.h).
$(BUILD)/datadir.o: CFLAGS_ALL += -DFLUID_DATADIR_DEFAULT='"$(DATADIR)/fluid"'

# The manual page: hand-written, with the key table generated from the binary.
MAN_DATE = $(shell date -u +%Y-%m-%d)
$(BUILD)/fluid.1: man/fluid.1.in $(BUILD)/fluid
	@{ sed -n '1,/^@KEYS@$$/p' $< | sed '$$d'; $(BUILD)/fluid keys --man; sed '1,/^@KEYS@$$/d' $<; } | \
	    sed -e 's|@VERSION@|$(shell sed -n 's/^#define FLUID_VERSION "\(.*\)"/\1/p' include/fluid/util.h)|' \
	        -e 's|@DATE@|$(MAN_DATE)|' -e 's|@DATADIR@|$(DATADIR)/fluid|' -e 's|@DOCDIR@|$(DOCDIR)|' > $@.tmp
	@mv $@.tmp $@
man: $(BUILD)/fluid.1

$(BUILD)/libfluid.a: $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(BUILD)/%.o: src/%.c | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -MMD -MP -c -o $@ $<

$(BUILD)/tests/%.o: tests/%.c | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests $(shell pkg-config --cflags cmocka 2>/dev/null) -MMD -MP -c -o $@ $<

$(BUILD)/tests/test_%: $(BUILD)/tests/test_%.o $(BUILD)/libfluid.a
	$(CC) -o $@ $^ $(TEST_LIBS) $(LDLIBS_ALL)

# The corpus replay links the fuzz target itself.
$(BUILD)/tests/fuzz_scene.o: tests/fuzz/fuzz_scene.c | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -MMD -MP -c -o $@ $<
$(BUILD)/tests/test_fuzz: $(BUILD)/tests/test_fuzz.o $(BUILD)/tests/fuzz_scene.o $(BUILD)/libfluid.a
	$(CC) -o $@ $^ $(TEST_LIBS) $(LDLIBS_ALL)

# libFuzzer on the scene loader and --set (needs clang): runs FUZZ_SECONDS,
# starting from tests/fuzz/corpus/ and the shipped scenes; new inputs that
# reach new code are kept in build-fuzz/corpus/ (copy the interesting ones,
# and every crash once fixed, into tests/fuzz/corpus/: make test replays it).
FUZZ_SECONDS ?= 60
FUZZ_CC      ?= clang
FUZZ_FLAGS    = -std=c11 -D_DEFAULT_SOURCE -O1 -g -fsanitize=fuzzer,address,undefined \
                -fno-sanitize-recover=all -Iinclude $(PKG_CFLAGS)
fuzz: deps
	@command -v $(FUZZ_CC) >/dev/null || { echo "make fuzz needs clang and its sanitizer runtimes: apt-get install clang libclang-rt-14-dev"; exit 2; }
	@mkdir -p build-fuzz/corpus
	$(FUZZ_CC) $(FUZZ_FLAGS) -o build-fuzz/fuzz_scene tests/fuzz/fuzz_scene.c \
	    src/scene.c src/util.c src/signals.c src/record.c $(shell pkg-config --libs inih libcjson) -lm
	build-fuzz/fuzz_scene -max_total_time=$(FUZZ_SECONDS) -max_len=8192 -timeout=10 \
	    build-fuzz/corpus tests/fuzz/corpus scenes scenes/verification

run: $(BUILD)/fluid
	$(BUILD)/fluid run $(SCENE) $(ARGS)

STUDY ?= orifice
study: $(BUILD)/fluid
	$(BUILD)/fluid study scenes/studies/$(STUDY).study $(ARGS)

# Tests run from the repository root so they can find scenes/ and tests/data/.
# `make test` builds both configurations, then runs all their programs, the
# sanitizer build's first (the slowest), JOBS at a time (default: the cores;
# most tests are single-threaded): each one's output is printed whole when it
# ends, with its wall time, and every program runs even when one fails.
JOBS     ?= $(shell nproc 2>/dev/null || echo 2)
SAN_TEST := SANITIZE=address,undefined
test: deps
	@$(MAKE) --no-print-directory -j$(JOBS) test-build
	@$(MAKE) --no-print-directory -j$(JOBS) $(SAN_TEST) test-build
	@$(MAKE) --no-print-directory -j$(JOBS) -k -Otarget \
	    $(addprefix test-run/build-san/tests/,$(TEST_NAMES)) $(addprefix test-run/,$(TESTS)) \
	    || { echo "SOME TESTS FAILED"; exit 1; }
	@echo "all tests passed (build, build-san)"

test-build: $(TESTS) $(BUILD)/fluid

# One configuration, one program after another.
test-plain: test-build
	@$(MAKE) --no-print-directory -k $(addprefix test-run/,$(TESTS)) \
	    || { echo "SOME TESTS FAILED ($(BUILD))"; exit 1; }
	@echo "all tests passed ($(BUILD))"

# test-run/<build>/tests/<name>: run that program with its build's fluid
# (<build>/tests/<name> -> <build>/fluid).
test-run/%:
	@t0=$$(date +%s.%N); \
	MAKEFLAGS= OMP_WAIT_POLICY=PASSIVE FLUID_BIN=$(dir $(patsubst %/,%,$(dir $*)))fluid ASAN_OPTIONS=detect_leaks=1 \
	    LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0 $* 2>&1; rc=$$?; \
	echo "== $* $$( [ $$rc -eq 0 ] && echo passed || echo FAILED ) in $$(awk "BEGIN { printf \"%.1f\", $$(date +%s.%N) - $$t0 }") s"; \
	exit $$rc

bench: $(BUILD)/fluid
	$(BUILD)/fluid bench --dim 3 --particles 100000 --steps 50 --threads 2
	$(BUILD)/fluid bench --dim 2 --particles 100000 --steps 50 --threads 2
	$(BUILD)/fluid bench --dim 3 --particles 100000 --steps 20 --threads 2 --solver dfsph
	$(BUILD)/fluid bench --dim 3 --particles 100000 --steps 20 --threads 2 --solver dfsph \
	    --solve-acceleration chebyshev --max-density-error 2.5e-4

# Verification cases against analytic answers (scenes/verification/); the
# table is the README's "Verification" section; every case runs with both solvers.
verify: $(BUILD)/fluid
	$(BUILD)/fluid verify --solver both $(ARGS)

hdr-check: deps
	@for h in $(HDRS); do \
	    echo "#include \"$$h\"" | $(CC) $(CFLAGS_ALL) -x c -fsyntax-only -Iinclude - || exit 1; \
	done; echo "all headers self-contained"

format:
	@command -v clang-format >/dev/null || { echo "make format needs clang-format: apt-get install clang-format"; exit 2; }
	clang-format -i src/*.c include/fluid/*.h tests/*.c tests/*.h

# What `make install` puts where; uninstall removes exactly this list.
SCENES_INST  := $(wildcard scenes/*.scene)
STUDIES_INST := $(wildcard scenes/studies/*.study)
VERIFY_INST  := $(wildcard scenes/verification/*.scene)
DOCS_INST    := $(wildcard docs/*.png docs/*.md)
SHARE        := $(DESTDIR)$(DATADIR)/fluid
INSTALLED    := $(DESTDIR)$(BINDIR)/fluid $(DESTDIR)$(MANDIR)/man1/fluid.1 \
                $(addprefix $(SHARE)/,$(SCENES_INST) $(STUDIES_INST) $(VERIFY_INST)) \
                $(DESTDIR)$(DOCDIR)/README.md $(addprefix $(DESTDIR)$(DOCDIR)/,$(DOCS_INST))

install: $(BUILD)/fluid $(BUILD)/fluid.1
	$(INSTALL) -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(MANDIR)/man1 $(SHARE)/scenes/studies \
	    $(SHARE)/scenes/verification $(DESTDIR)$(DOCDIR)/docs
	$(INSTALL) -m 755 $(BUILD)/fluid $(DESTDIR)$(BINDIR)/fluid
	$(INSTALL) -m 644 $(BUILD)/fluid.1 $(DESTDIR)$(MANDIR)/man1/fluid.1
	$(INSTALL) -m 644 $(SCENES_INST) $(SHARE)/scenes/
	$(INSTALL) -m 644 $(STUDIES_INST) $(SHARE)/scenes/studies/
	$(INSTALL) -m 644 $(VERIFY_INST) $(SHARE)/scenes/verification/
	$(INSTALL) -m 644 README.md $(DESTDIR)$(DOCDIR)/README.md
	$(INSTALL) -m 644 $(DOCS_INST) $(DESTDIR)$(DOCDIR)/docs/

# Only our files, then our folders if they are left empty.
uninstall:
	rm -f $(INSTALLED)
	-rmdir $(SHARE)/scenes/studies $(SHARE)/scenes/verification $(SHARE)/scenes $(SHARE) \
	    $(DESTDIR)$(DOCDIR)/docs $(DESTDIR)$(DOCDIR) 2>/dev/null

clean:
	rm -rf build build-san build-fuzz out $(DEPS_STAMP)

-include $(LIB_OBJ:.o=.d) $(MAIN_OBJ:.o=.d) $(TESTS:=.d) $(BUILD)/tests/fuzz_scene.d
