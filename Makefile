# dynatrack: `make demo` and `make test` on a fresh machine do all the set-up (MuJoCo, ONNX Runtime
# and FFmpeg included, each from a PyPI wheel into third_party/).
CARGO ?= cargo
BIN := target/release/dynatrack

.PHONY: all build demo test bench mujoco onnxruntime ffmpeg third-party clean

all: build

# Installs MuJoCo's shared library into third_party/mujoco/lib (once; idempotent).
mujoco:
	@bash scripts/install-mujoco.sh

# ONNX Runtime's library (the BlazePose models) into third_party/onnxruntime/lib.
onnxruntime:
	@bash scripts/install-onnxruntime.sh

# An ffmpeg program (video decoding for `dynatrack sequence`) into third_party/ffmpeg, unless the system has one.
ffmpeg:
	@bash scripts/install-ffmpeg.sh

third-party: mujoco onnxruntime ffmpeg

build: third-party
	$(CARGO) build --release --bin dynatrack

demo: build
	$(BIN) demo --out out/demo

# The tests, and a summary line of those skipped for want of the shared data (scripts/test.sh).
test: third-party
	CARGO=$(CARGO) bash scripts/test.sh

bench: third-party
	$(CARGO) bench --workspace

clean:
	$(CARGO) clean
