#!/usr/bin/env bash
# End-to-end run of the speed-against-error tools on a tiny render: reference as two jobs and
# with resume, merge (and its refusals, an incomplete set), compare, converge (and a sweep split
# with --only and joined with --combine). Usage: cli_tools_test.sh PAPRSEK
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

# The same sweep, one configuration per job, then combined: the same outputs but the seconds.
sweep=(--ref whole.exr --spp 8 --threads 1 --config 'direct=mis survival=rr-albedo'
  --config 'direct=bsdf' --config 'direct=light')
"$P" converge "${small[@]}" "${sweep[@]}" -o whole-sweep --quiet > /dev/null
for i in 2 0 1; do "$P" converge "${small[@]}" "${sweep[@]}" --only $i -o job --quiet; done
[ -s job.part-1.json ] || fail "converge --only wrote no part"
[ ! -e job.csv ] || fail "converge --only wrote the outputs of a whole sweep"
"$P" converge --combine job.part-0.json job.part-2.json job.part-1.json -o combined --quiet >/dev/null
for f in combined.csv combined.md combined.gp; do [ -s "$f" ] || fail "combine wrote no $f"; done
if command -v gnuplot > /dev/null; then [ -s combined.png ] || fail "combine: no plot"; fi
# Errors are deterministic (same seed, thread-count independent); seconds are not.
cut -d, -f1,3- whole-sweep.csv > a.txt
cut -d, -f1,3- combined.csv > b.txt
cmp -s a.txt b.txt || fail "combined sweep differs from the one-machine sweep: $(diff a.txt b.txt)"
[ "$(wc -l < b.txt)" -eq 13 ] || fail "expected 3 x 4 points: $(cat b.txt)"
grep -q "8 spp per configuration, 1 thread(s)" combined.md || fail "table header: $(head -1 combined.md)"
if "$P" converge --combine job.part-0.json job.part-2.json -o bad 2>err.txt; then
  fail "combined an incomplete sweep"
fi
grep -q "incomplete: no part for configuration(s) 1 ('direct=bsdf') of 3" err.txt ||
  fail "unclear message: $(cat err.txt)"
[ ! -e bad.csv ] || fail "a refused combine left a file"
if "$P" converge "${small[@]}" "${sweep[@]}" --only 3 -o job 2>err.txt; then fail "accepted --only 3"; fi
grep -q -- "--only: '3' is not a configuration index 0..2" err.txt || fail "unclear: $(cat err.txt)"
echo '{"format": "paprsek converge part", "version": 1}' > broken.json
if "$P" converge --combine broken.json -o bad 2>err.txt; then fail "combined a broken part"; fi
grep -q "broken.json: field 'index' is missing" err.txt || fail "unclear message: $(cat err.txt)"
ls | grep -q '\.tmp' && fail "temporary files left: $(ls)"
echo "cli tools: ok"
