#!/usr/bin/env bash
# CI of the Python package: a fresh venv, maturin and the test tools from
# PyPI, `pip install ./python`, then pytest against the CLI binary.
# Run from anywhere; .ci/run calls it after the cargo tests. It builds in the
# root's target folder ($CARGO_TARGET_DIR, default target/) so the crates
# whose features match are not built twice, and compares with
# $SPACEARM_BIN (default: the release binary there, built if missing).
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"
export SPACEARM_BIN="${SPACEARM_BIN:-$CARGO_TARGET_DIR/release/spacearm}"
start=$SECONDS

cargo fmt --manifest-path python/Cargo.toml -- --check
[ -x "$SPACEARM_BIN" ] || cargo build --release --bin spacearm

# Debian's python3 has no venv/ensurepip without python3-venv.
if ! python3 -c 'import venv, ensurepip' 2>/dev/null; then
    if command -v apt-get >/dev/null; then
        apt-get update -qq && apt-get install -y -qq python3 python3-venv >/dev/null
    else
        echo "python/ci.sh: python3 with the venv module is needed" >&2
        exit 1
    fi
fi

venv="$(mktemp -d)"
trap 'rm -rf "$venv"' EXIT
python3 -m venv "$venv"
export PATH="$venv/bin:$PATH"   # maturin's build backend calls the maturin binary
"$venv/bin/python" -m pip install -q --disable-pip-version-check maturin pytest numpy pandas matplotlib
# The venv's maturin (from PyPI) builds the wheel: no second download.
"$venv/bin/python" -m pip install -q --disable-pip-version-check --no-build-isolation ./python
built=$SECONDS
# From the root, so that python/spacearm (the sources) does not shadow the installed package.
"$venv/bin/python" -m pytest -q -p no:cacheprovider python/tests
echo "python/ci.sh: venv and build $((built - start)) s, tests $((SECONDS - built)) s"
