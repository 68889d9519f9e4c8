#!/usr/bin/env bash
# Python CI of the `modlearn` package, as a new user would meet it: a fresh
# virtual environment, one `pip install` of this folder (maturin builds the
# Rust extension from source), the test dependencies, then pytest.
#
#   bash crates/modlearn-py/ci.sh        (from anywhere; needs cargo and python3 >= 3.9)
#
# Also checks the crate's formatting and lints (it is outside the main
# workspace, so the workspace's `cargo fmt --all` / `cargo clippy --workspace`
# do not see it), and builds the CLI binary that the equality tests run.
# MODLEARN_SKIP_RAY=1 skips installing Ray (its test then skips with a message).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
export CARGO_TERM_COLOR=never
started=$(date +%s)
step() { echo "== python: $1 ($(( $(date +%s) - started )) s)"; }

step "format and lints of crates/modlearn-py"
(cd "$here" && cargo fmt -- --check)
(cd "$here" && cargo clippy -q --all-targets -- -D warnings)

step "the CLI binary, for the equality tests"
(cd "$repo" && cargo build -q --release -p modlearn-cli)
export MODLEARN_CLI="${CARGO_TARGET_DIR:-$repo/target}/release/modlearn"

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
step "fresh venv in $tmp/venv"
python3 -m venv "$tmp/venv"
py="$tmp/venv/bin/python"
"$py" -m pip install -q --upgrade pip

step "pip install crates/modlearn-py"
"$py" -m pip install -q "$here"
step "test dependencies"
"$py" -m pip install -q pettingzoo numpy gymnasium pytest
if [ "${MODLEARN_SKIP_RAY:-0}" != 1 ]; then
  step "ray[tune] (for the Ray Tune example's test)"
  "$py" -m pip install -q "ray[tune]" || echo "WARNING: ray[tune] could not be installed: its test will be skipped"
fi

step "pytest"
cd "$here/tests"
set +e
"$py" -m pytest -q -p no:cacheprovider -rs .
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "pytest collected no tests: that is a failure here"
  exit 1
fi
step "done (pytest exit $rc)"
exit "$rc"
