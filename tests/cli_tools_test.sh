#!/usr/bin/env bash
# End-to-end run of the speed-against-error tools on a tiny render: reference as two jobs and
# with resume, merge (and its refusals, an incomplete set), compare, converge.
# Usage: cli_tools_test.sh PAPRSEK
set -euo pipefail
P=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir"
fail() { echo "FAIL: $*" >&2; exit 1; }
small=(--width 32 --height 24)

"$P" reference "${small[@]}" --spp 8 --jobs 2 --job 0 -o j0.exr --quiet
"$P" reference "${small[@]}" --spp 8 --jobs 2 --job 1 -o j1.exr --quiet
"$P" merge j0.exr j1.exr -o merged.exr --quiet
[ -f merged.png ] || fail "merge wrote no PNG"
# The same 8 samples in one job, written at checkpoints of 2 spp, interrupted and resumed.
"$P" reference "${small[@]}" --spp 4 --checkpoint 2 -o whole.exr --quiet
"$P" reference "${small[@]}" --spp 8 --checkpoint 2 -o whole.exr --resume --quiet
out=$("$P" compare merged.exr whole.exr --error-png err.png)
echo "$out"
echo "$out" | grep -q "^relMSE" || fail "compare prints no relMSE"
mse=$(echo "$out" | awk '$1 == "MSE" { print $2 }')
awk -v m="$mse" 'BEGIN { exit !(m < 1e-10) }' || fail "merged jobs differ from one render: MSE $mse"
[ -f err.png ] || fail "no error PNG"

# Refusals: shared samples, different settings (exit code 1, a message naming the problem).
if "$P" merge j0.exr j0.exr -o bad.exr 2>err.txt; then fail "merged a render with itself"; fi
grep -q "not independent" err.txt || fail "unclear message: $(cat err.txt)"
"$P" render "${small[@]}" --spp 2 --first-sample 100 --direct bsdf -o bsdf.exr --quiet
if "$P" merge j0.exr bsdf.exr -o bad.exr 2>err.txt; then fail "merged different settings"; fi
grep -q "paprsek.setting.direct" err.txt || fail "unclear message: $(cat err.txt)"
[ ! -e bad.exr ] || fail "a refused merge left a file"

# Job arrays: the whole range, bad job numbers, and a merge over an incomplete set.
[ "$("$P" reference "${small[@]}" --spp 8 --seed 3 --first-sample 16 --print-range)" = "3:16+8" ] ||
  fail "--print-range"
if "$P" reference "${small[@]}" --spp 8 --jobs 0 -o x.exr 2>err.txt; then fail "accepted --jobs 0"; fi
grep -q -- "--jobs: '0' is not a whole number >= 1" err.txt || fail "unclear message: $(cat err.txt)"
if "$P" reference "${small[@]}" --spp 8 --jobs 2 --job 2 -o x.exr 2>err.txt; then fail "accepted J = K"; fi
grep -q -- "--job 2 must be below --jobs 2" err.txt || fail "unclear message: $(cat err.txt)"
"$P" merge --expect 0:0+8 j0.exr j1.exr -o expected.exr --quiet
"$P" merge --expect 0:0+4 j0.exr -o single.exr --quiet  # a job array of one
"$P" reference "${small[@]}" --spp 16 --jobs 4 --job 0 -o q0.exr --quiet
"$P" reference "${small[@]}" --spp 16 --jobs 4 --job 3 -o q3.exr --quiet
if "$P" merge --expect 0:0+16 q0.exr q3.exr -o bad.exr 2>err.txt; then fail "merged an incomplete set"; fi
grep -q "incomplete: samples 0:4+8 are missing (expected 0:0+16" err.txt ||
  fail "unclear message: $(cat err.txt)"
if "$P" merge --expect 0:0 q0.exr -o bad.exr 2>err.txt; then fail "accepted a bad --expect"; fi
grep -q -- "--expect: '0:0' is not a list of sample ranges" err.txt || fail "unclear: $(cat err.txt)"
[ ! -e bad.exr ] || fail "a refused merge left a file"

# Converge: two configurations, outputs written.
"$P" converge "${small[@]}" --ref whole.exr --time 0.2 --spp 8 \
  --config 'direct=mis survival=rr-albedo' --config 'direct=bsdf' -o conv --quiet > table.md
for f in conv.csv conv.md conv.gp; do [ -s "$f" ] || fail "converge wrote no $f"; done
[ "$(grep -c '^direct=mis survival=rr-albedo,' conv.csv)" -eq 4 ] || fail "expected 1..8 spp: $(cat conv.csv)"
grep -q "vs best" table.md || fail "no efficiency table"
if command -v gnuplot > /dev/null; then [ -s conv.png ] || fail "no plot"; fi
if "$P" converge "${small[@]}" --ref whole.exr --time 0.1 --seed 0 -o x --quiet 2>err.txt; then
  fail "converge accepted the reference's seed"
fi
grep -q "reference's" err.txt || fail "unclear message: $(cat err.txt)"
ls | grep -q '\.tmp' && fail "temporary files left: $(ls)"
echo "cli tools: ok"
