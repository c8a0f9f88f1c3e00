# dynatrack: `make demo` and `make test` on a fresh machine do all the set-up (MuJoCo included).
CARGO ?= cargo
BIN := target/release/dynatrack

.PHONY: all build demo test bench mujoco clean

all: build

# Installs MuJoCo's shared library into third_party/mujoco/lib (once; idempotent).
mujoco:
	@bash scripts/install-mujoco.sh

build: mujoco
	$(CARGO) build --release --bin dynatrack

demo: build
	$(BIN) demo --out out/demo

# The tests, and a summary line of those skipped for want of the shared data (scripts/test.sh).
test: mujoco
	CARGO=$(CARGO) bash scripts/test.sh

bench: mujoco
	$(CARGO) bench --workspace

clean:
	$(CARGO) clean
