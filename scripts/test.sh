#!/usr/bin/env bash
# `make test`: the workspace's tests, then one summary line saying how many were skipped and why
# (printed after failures too; the exit status is the tests').
# Tests that need the shared data (`../shared/data`, or $DYNATRACK_DATA) are
# `#[ignore = "needs the shared data"]`: they run when that folder exists, or always when
# DYNATRACK_REQUIRE_DATA=1 (CI), where a missing folder fails them; otherwise they are counted.
# The check of a report in headless Chromium (scripts/check-report-chromium.sh, run by a test of
# crates/dynatrack/tests/cli.rs) passes without checking when there is no `chromium`; the
# summary line says so. The Python package's tests (python/tests) run last, in
# third_party/pyenv (scripts/install-python.sh), and count in the exit status.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo="${CARGO:-cargo}"
data="${DYNATRACK_DATA:-../shared/data}"
reason="needs the shared data"
status=0
if [ "${DYNATRACK_REQUIRE_DATA:-0}" = 1 ] || [ -d "$data" ]; then
    "$cargo" test --workspace --no-fail-fast -- --include-ignored || status=$?
    echo "test summary: 0 tests skipped (those that need the shared data ran on $data)"
else
    log="$(mktemp)"
    trap 'rm -f "$log"' EXIT
    "$cargo" test --workspace --no-fail-fast 2>&1 | tee "$log" || status=$?
    skipped="$(grep -c "\.\.\. ignored, $reason\$" "$log" || true)"
    echo "test summary: $skipped tests skipped because each $reason, not found at $data (set DYNATRACK_DATA; CI sets DYNATRACK_REQUIRE_DATA=1 and skips none)"
fi
# The Python package (python/tests, pytest): built and installed into third_party/pyenv as
# `python -m pip install .` builds it (the release profile, sharing target/release), with the
# command line it is compared with built in the same profile.
started=$SECONDS
if bash scripts/install-python.sh; then
    py="$PWD/third_party/pyenv/bin"
    PATH="$py:$PATH" "$py/python" -m pip install --quiet --disable-pip-version-check --no-build-isolation . &&
        "$cargo" build --release --bin dynatrack &&
        DYNATRACK_BIN="$PWD/target/release/dynatrack" "$py/python" -m pytest -q python/tests || status=$?
else
    status=1
fi
echo "test summary: the Python package's build and tests took $((SECONDS - started)) s"
if ! command -v chromium >/dev/null && ! command -v chromium-browser >/dev/null; then
    echo "test summary: the report's headless-browser check skipped: chromium not found (apt-get install chromium)"
fi
exit "$status"
