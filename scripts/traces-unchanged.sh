#!/usr/bin/env bash
# Checks that a refactor leaves every shipped scenario's outputs unchanged.
#
#   scripts/traces-unchanged.sh record DIR   # run every scenario, keep trace.csv + summary.json in DIR
#   scripts/traces-unchanged.sh check DIR    # run them again and compare byte for byte with DIR
#
# summary.json is compared without `wall_time_s` and `git_commit` (they differ between any two runs).
# Uses the release binary (built first); exit 1 on any difference.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:?usage: record|check DIR}
dir=${2:?usage: record|check DIR}
cargo build --release --quiet
bin=${CARGO_TARGET_DIR:-target}/release/dynimp
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
status=0
for f in $(find scenarios -name '*.toml' -not -path 'scenarios/base/*' | sort); do  # bases are extended, not run
  name=${f#scenarios/}
  name=${name%.toml}
  out="$work/${name//\//__}"
  "$bin" run "$f" --out "$out" --quiet --no-plots
  python3 - "$out/summary.json" > "$out/summary.stripped.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s.pop("wall_time_s", None); s.pop("git_commit", None)
print(json.dumps(s, indent=1, sort_keys=False))
PY
  target="$dir/${name//\//__}"
  if [ "$mode" = record ]; then
    mkdir -p "$target"
    cp "$out/trace.csv" "$out/summary.stripped.json" "$target/"
  else
    for file in trace.csv summary.stripped.json; do
      if cmp -s "$out/$file" "$target/$file"; then
        echo "same:    $name/$file"
      else
        echo "DIFFERS: $name/$file"; status=1
      fi
    done
  fi
done
if [ "$mode" = check ]; then
  if [ $status -eq 0 ]; then echo "all traces and summaries identical"; else echo "outputs changed"; fi
fi
exit $status
