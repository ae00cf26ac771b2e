#!/usr/bin/env bash
# Speed figures with their baseline measured in the same session
# (docs/inverse.md, "Effort and speed"): the scipy baseline
# (benches/baseline_scipy.py; numpy + scipy, not needed by CI) and precrash
# in-process (benches/figures.rs), then the ratio per case.
# Run from the repository root: bash benches/compare.sh
set -euo pipefail
cd "$(dirname "$0")/.."
out="$(mktemp -d)"
python3 benches/baseline_scipy.py --runs 31 | tee "$out/scipy.txt"
cargo bench --quiet --bench figures | tee "$out/precrash.txt"
echo
echo "case                       scipy ms   precrash ms   ratio (scipy / precrash)"
while read -r _ name ms; do
  p="$(awk -v n="$name" '$1 == "precrash_ms" && $2 == n { print $3 }' "$out/precrash.txt")"
  [ -n "$p" ] || continue
  awk -v n="$name" -v s="$ms" -v p="$p" 'BEGIN { printf "%-26s %9.3f %13.3f %10.2fx\n", n, s, p, s / p }'
done < <(grep '^baseline_ms' "$out/scipy.txt")
