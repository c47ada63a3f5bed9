# seqmorph: `make demo` and `make test` each install what is missing
# (Debian/Ubuntu packages, with apt-get) and build first.

PYTHON := /usr/bin/python3
BUILD := build
SANITIZE_BUILD := build-sanitize
EXTENSION := seqmorph/_core.abi3.so

BUILD_PACKAGES := gcc pkg-config meson ninja-build python3-dev python3-numpy python3-mesonpy \
	libsuitesparse-dev libopenblas-dev
TEST_PACKAGES := python3-pytest python3-scipy blender patchelf
ADDON_PACKAGES := patchelf
DEMO_PACKAGES := blender

.PHONY: all deps test-deps build test test-c test-sanitize test-python test-blender demo bench \
	addon clean

all: build

deps:
	@scripts/install-debian-packages $(BUILD_PACKAGES)

test-deps: deps
	@scripts/install-debian-packages $(TEST_PACKAGES)

$(BUILD)/build.ninja:
	meson setup $(BUILD) -Dpython=$(PYTHON)

# Afterwards `import seqmorph` works from the repository root.
build: $(BUILD)/build.ninja
	ninja -C $(BUILD)
	ln -sf ../$(BUILD)/_core.abi3.so $(EXTENSION)

test: test-deps build test-c test-sanitize test-python test-blender

test-c: build
	meson test -C $(BUILD) --print-errorlogs

# The C unit tests again under AddressSanitizer and UndefinedBehaviorSanitizer.
test-sanitize:
	@[ -f $(SANITIZE_BUILD)/build.ninja ] || meson setup $(SANITIZE_BUILD) -Dpython=$(PYTHON) \
		-Dbuildtype=debug -Db_sanitize=address,undefined -Db_lundef=false \
		-Dc_args=-fno-sanitize-recover=all
	ninja -C $(SANITIZE_BUILD)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
		meson test -C $(SANITIZE_BUILD) --print-errorlogs

test-python: build
	$(PYTHON) -m pytest -q -p no:cacheprovider tests

# tests/blender runs inside Blender's own Python (Debian's Blender uses the system one).
test-blender: build
	blender -b --factory-startup --python-exit-code 1 --python-expr \
		"import sys, pytest; sys.exit(pytest.main(['-q', '-p', 'no:cacheprovider', 'tests/blender']))"

# Blender renders the demo's pictures and saves its scene.
demo: deps build
	@scripts/install-debian-packages $(DEMO_PACKAGES)
	$(PYTHON) examples/demo.py --out demo-out

# dist/seqmorph-addon-VERSION.zip (Blender 3.4+) and dist/seqmorph-extension-VERSION.zip (4.2+).
addon: deps build
	@scripts/install-debian-packages $(ADDON_PACKAGES)
	$(PYTHON) scripts/package_addon.py --out dist

bench: deps build
	$(PYTHON) bench/bench_kernels.py
	$(PYTHON) bench/bench_cage.py
	$(PYTHON) bench/bench_xparam.py
	$(PYTHON) bench/bench_scaling.py
	$(PYTHON) bench/bench_transfer.py
	$(PYTHON) bench/bench_blend.py
	$(PYTHON) bench/bench_morph.py
	$(PYTHON) bench/bench_goals.py
	@if command -v blender >/dev/null; then \
		blender -b --factory-startup --python bench/bench_addon.py 2>&1 | grep -E "^(reading|Strategy|Live)"; fi

clean:
	rm -rf $(BUILD) $(SANITIZE_BUILD) $(EXTENSION) demo-out dist
