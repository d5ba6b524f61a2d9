#!/bin/sh
# Runs every test program, checks that core's objects reference no heap and no GL symbol,
# and prints the total as "N passed, N failed[, N skipped]".
# Usage: run.sh BUILD CORE_OBJECTS... -- TEST_PROGRAMS...
#        run.sh --expect-fail BUILD -- TEST_PROGRAMS...   (make check-broken: each program
#        must report at least one failed test; one that passes, skips or ran nothing is a failure)
# A program that ran no test at all ("0 passed, 0 failed", e.g. no GL context) is a failure
# where GL is required (CI=true, or ALVIS_REQUIRE_GL=1 as .ci/run sets) and a skip elsewhere.
expect_fail=0
if [ "$1" = "--expect-fail" ]; then expect_fail=1; shift; fi
build=$1; shift
objs=""
while [ $# -gt 0 ] && [ "$1" != "--" ]; do objs="$objs $1"; shift; done
[ "$1" = "--" ] && shift
require_gl=0
if [ "${CI:-}" = true ] || [ "${ALVIS_REQUIRE_GL:-0}" = 1 ]; then require_gl=1; fi
pass=0; fail=0; skip=0
# core purity: allocation-free and GL-free, proven on the objects themselves
if [ -n "$objs" ]; then
  bad=$(nm -u $objs | grep -E ' (malloc|calloc|realloc|free|gl[A-Z][A-Za-z0-9]*|egl[A-Z][A-Za-z0-9]*|fopen|printf|fprintf)$' | sort -u | tr '\n' ' ')
  if [ -n "$bad" ]; then echo "FAIL core purity: core objects reference: $bad"; fail=$((fail+1)); else echo "ok   core purity (no heap, GL or I/O symbols in core/)"; pass=$((pass+1)); fi
fi
now() { date +%s.%N 2>/dev/null || date +%s; }
for t in "$@"; do
  t0=$(now)
  out=$("$t" 2>&1); rc=$?
  secs=$(echo "$t0 $(now)" | awk '{ printf "%.1f", $2 - $1 }')
  line=$(printf '%s\n' "$out" | grep -E '^[0-9]+ passed, [0-9]+ failed' | tail -n 1)
  if [ -z "$line" ]; then
    printf '%s\n' "$out"; echo "FAIL $t: exit $rc, no summary line"; fail=$((fail+1)); continue
  fi
  p=$(echo "$line" | sed 's/^\([0-9]*\) passed.*/\1/')
  f=$(echo "$line" | sed 's/.* \([0-9]*\) failed.*/\1/')
  s=$(echo "$line" | sed -n 's/.* \([0-9]*\) skipped.*/\1/p'); s=${s:-0}
  if [ "$expect_fail" -eq 1 ]; then
    # the broken build: every program must catch it with a failed test of its own
    if [ "$f" -gt 0 ] && [ "$rc" -ne 0 ]; then
      echo "ok   $(basename "$t") fails on the broken build: $line"; pass=$((pass+1))
    else
      printf '%s\n' "$out" | grep -E '^(FAIL|SKIP)'
      echo "FAIL $(basename "$t") does not fail on the broken build: $line"; fail=$((fail+1))
    fi
    continue
  fi
  if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi
  if [ "$p" -eq 0 ] && [ "$f" -eq 0 ] && [ "$s" -eq 0 ]; then
    # ran nothing: never an "ok"
    if [ "$require_gl" -eq 1 ]; then
      printf '%s\n' "$out"; echo "FAIL $(basename "$t"): ran no test ($line; GL is required here)"
      fail=$((fail+1))
    else
      echo "SKIP $(basename "$t"): ran no test ($line)"; skip=$((skip+1))
    fi
    continue
  fi
  [ "$f" -ne 0 ] && printf '%s\n' "$out" | grep -E '^(FAIL|SKIP)'
  [ "$f" -eq 0 ] && printf '%s\n' "$out" | grep -E '^SKIP'
  echo "$( [ "$f" -eq 0 ] && echo ok || echo FAIL )   $(basename "$t"): $line ($secs s)"
  pass=$((pass+p)); fail=$((fail+f)); skip=$((skip+s))
done
if [ "$skip" -gt 0 ]; then echo "total: $pass passed, $fail failed, $skip skipped"; else echo "total: $pass passed, $fail failed"; fi
[ "$fail" -eq 0 ]
