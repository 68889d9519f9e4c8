#!/usr/bin/env bash
# Python CI of the `modlearn` package, as a user would meet it: maturin builds
# the abi3 wheel, a fresh virtual environment installs that wheel (not the
# source tree), the test dependencies, then pytest runs against it.
#
#   bash crates/modlearn-py/ci.sh        (from anywhere; needs cargo and python3 >= 3.9)
#
# Also checks the crate's formatting and lints (it is outside the main
# workspace, so the workspace's `cargo fmt --all` / `cargo clippy --workspace`
# do not see it), and builds the CLI binary that the equality tests run.
#
# Optional dependencies:
# - MODLEARN_SKIP_RAY=1 skips installing Ray (its test then skips with a message).
# - torch: PyPI serves only CUDA builds of torch for Linux (about 3 GB with
#   their nvidia-* wheels), so CI installs torch only from a CPU-only wheel in
#   pip's find-links folder (/opt/wheels here); without one, Stable-Baselines3
#   is not installed and the SB3/PPO tests skip with a message.
#   MODLEARN_TORCH=pypi installs torch from PyPI anyway.
# MODLEARN_WHEEL_DIR=DIR keeps the built wheel in DIR.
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
wheels="${MODLEARN_WHEEL_DIR:-$tmp/wheels}"

step "the abi3 wheel (maturin build --release)"
python3 -m venv "$tmp/build"
"$tmp/build/bin/python" -m pip install -q --upgrade pip
"$tmp/build/bin/python" -m pip install -q "maturin>=1.7,<2"
(cd "$here" && "$tmp/build/bin/maturin" build --release --quiet --out "$wheels")
wheel="$(ls "$wheels"/modlearn-*-abi3-*.whl | head -n 1)"
echo "built $(basename "$wheel")"

step "fresh venv in $tmp/venv, the wheel installed"
python3 -m venv "$tmp/venv"
py="$tmp/venv/bin/python"
"$py" -m pip install -q --upgrade pip
"$py" -m pip install -q "$wheel"
# The tests must import the installed wheel, never the source tree.
(cd "$tmp" && "$py" -c "import modlearn, sys; f = modlearn.__file__; print('modlearn from', f); sys.exit(0 if '$tmp/venv' in f else 1)")

step "test dependencies"
"$py" -m pip install -q pettingzoo numpy gymnasium pytest supersuit
if [ "${MODLEARN_TORCH:-}" = pypi ]; then
  step "torch from PyPI (MODLEARN_TORCH=pypi; CUDA build, gigabytes) and stable-baselines3"
  "$py" -m pip install -q torch stable-baselines3
elif "$py" -m pip download -q --no-deps --no-index -d "$tmp/torch" torch >/dev/null 2>&1; then
  step "torch (a CPU-only wheel from pip's find-links) and stable-baselines3"
  "$py" -m pip install -q "$tmp/torch"/torch-*.whl
  "$py" -m pip install -q stable-baselines3
else
  echo "SKIP: no CPU-only torch wheel in pip's find-links (PyPI has only the CUDA build for Linux):"
  echo "      stable-baselines3 is not installed and the SB3/PPO tests (tests/test_sb3.py) will skip."
  echo "      Run with MODLEARN_TORCH=pypi to install torch from PyPI and run them."
fi
if [ "${MODLEARN_SKIP_RAY:-0}" != 1 ]; then
  step "ray[tune] (for the Ray Tune example's test)"
  "$py" -m pip install -q "ray[tune]" || echo "WARNING: ray[tune] could not be installed: its test will be skipped"
fi

step "pytest (against the installed wheel)"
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
