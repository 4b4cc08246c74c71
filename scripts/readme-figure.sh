#!/usr/bin/env bash
# Regenerates the README's figure, docs/reproduce_wipe_dynamic_force.svg: the nominal wipe's force with
# no, fixed and dynamic impedance, as `dynimp reproduce` draws it (Figure 14's counterpart).
# tests/it/readme_figure_is_current.rs fails when the committed file differs from what this writes.
#
#   scripts/readme-figure.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=${CARGO_TARGET_DIR:-target}/release/dynimp
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bin" reproduce --out "$work/reproduce" --quiet
cp "$work/reproduce/wipe_dynamic/force.svg" docs/reproduce_wipe_dynamic_force.svg
echo "wrote docs/reproduce_wipe_dynamic_force.svg"
