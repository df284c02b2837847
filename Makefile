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
#   make format          clang-format the sources
#   make clean

SCENE  ?= scenes/water_tower.scene
ARGS   ?=
BUILD  ?= build
SANITIZE ?=

CC     ?= cc
PKGS   := gsl libpng osmesa inih libcjson cairo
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
PKG_CFLAGS = $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
PKG_LIBS   = $(shell pkg-config --libs $(PKGS) 2>/dev/null)
TEST_LIBS  = $(shell pkg-config --libs cmocka 2>/dev/null)

LIB_SRC  := $(filter-out src/main.c,$(wildcard src/*.c))
LIB_OBJ  := $(LIB_SRC:src/%.c=$(BUILD)/%.o)
MAIN_OBJ := $(BUILD)/main.o
TESTS    := $(patsubst tests/%.c,$(BUILD)/tests/%,$(filter tests/test_%.c,$(wildcard tests/*.c)))
HDRS     := $(wildcard include/fluid/*.h)

DEPS_STAMP := .deps-ok

.SECONDARY:
.PHONY: all deps run study test test-plain test-san bench verify hdr-check format clean
all: $(BUILD)/fluid

# The stamp records a successful check; it is refreshed when the script changes.
deps: $(DEPS_STAMP)
$(DEPS_STAMP): scripts/deps.sh
	@sh scripts/deps.sh
	@touch $@

$(BUILD)/fluid: $(MAIN_OBJ) $(BUILD)/libfluid.a | $(DEPS_STAMP)
	$(CC) -o $@ $^ $(LDLIBS_ALL)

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

run: $(BUILD)/fluid
	$(BUILD)/fluid run $(SCENE) $(ARGS)

STUDY ?= orifice
study: $(BUILD)/fluid
	$(BUILD)/fluid study scenes/studies/$(STUDY).study $(ARGS)

# Tests run from the repository root so they can find scenes/ and tests/data/.
test: deps
	@$(MAKE) --no-print-directory test-plain
	@$(MAKE) --no-print-directory SANITIZE=address,undefined test-plain

test-plain: $(TESTS) $(BUILD)/fluid
	@failed=0; for t in $(TESTS); do \
	    echo "== $$t"; \
	    OMP_WAIT_POLICY=PASSIVE FLUID_BIN=$(BUILD)/fluid ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0 $$t || failed=1; \
	done; \
	if [ $$failed -ne 0 ]; then echo "SOME TESTS FAILED ($(BUILD))"; exit 1; fi; \
	echo "all tests passed ($(BUILD))"

bench: $(BUILD)/fluid
	$(BUILD)/fluid bench --dim 3 --particles 100000 --steps 50 --threads 2
	$(BUILD)/fluid bench --dim 2 --particles 100000 --steps 50 --threads 2

# Verification cases against analytic answers (scenes/verification/); the
# table is the README's "Verification" section.
verify: $(BUILD)/fluid
	$(BUILD)/fluid verify $(ARGS)

hdr-check: deps
	@for h in $(HDRS); do \
	    echo "#include \"$$h\"" | $(CC) $(CFLAGS_ALL) -x c -fsyntax-only -Iinclude - || exit 1; \
	done; echo "all headers self-contained"

format:
	@command -v clang-format >/dev/null || { echo "make format needs clang-format: apt-get install clang-format"; exit 2; }
	clang-format -i src/*.c include/fluid/*.h tests/*.c tests/*.h

clean:
	rm -rf build build-san out $(DEPS_STAMP)

-include $(LIB_OBJ:.o=.d) $(MAIN_OBJ:.o=.d) $(TESTS:=.d)
