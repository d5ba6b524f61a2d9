#!/bin/sh
# Runs every test program, checks that core's objects reference no heap and no GL symbol,
# and prints the total as "N passed, N failed".
# Usage: run.sh BUILD CORE_OBJECTS... -- TEST_PROGRAMS...
build=$1; shift
objs=""
while [ $# -gt 0 ] && [ "$1" != "--" ]; do objs="$objs $1"; shift; done
[ "$1" = "--" ] && shift
pass=0; fail=0; skip=0
# core purity: allocation-free and GL-free, proven on the objects themselves
bad=$(nm -u $objs | grep -E ' (malloc|calloc|realloc|free|gl[A-Z][A-Za-z0-9]*|egl[A-Z][A-Za-z0-9]*|fopen|printf|fprintf)$' | sort -u | tr '\n' ' ')
if [ -n "$bad" ]; then echo "FAIL core purity: core objects reference: $bad"; fail=$((fail+1)); else echo "ok   core purity (no heap, GL or I/O symbols in core/)"; pass=$((pass+1)); fi
for t in "$@"; do
  out=$("$t" 2>&1); rc=$?
  line=$(printf '%s\n' "$out" | grep -E '^[0-9]+ passed, [0-9]+ failed' | tail -n 1)
  if [ -z "$line" ]; then
    printf '%s\n' "$out"; echo "FAIL $t: exit $rc, no summary line"; fail=$((fail+1)); continue
  fi
  p=$(echo "$line" | sed 's/^\([0-9]*\) passed.*/\1/')
  f=$(echo "$line" | sed 's/.* \([0-9]*\) failed.*/\1/')
  s=$(echo "$line" | sed -n 's/.* \([0-9]*\) skipped.*/\1/p'); s=${s:-0}
  if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi
  [ "$f" -ne 0 ] && printf '%s\n' "$out" | grep -E '^(FAIL|SKIP)' 
  printf '%s\n' "$out" | grep -E '^SKIP'
  echo "$( [ "$f" -eq 0 ] && echo ok || echo FAIL )   $(basename "$t"): $line"
  pass=$((pass+p)); fail=$((fail+f)); skip=$((skip+s))
done
if [ "$skip" -gt 0 ]; then echo "total: $pass passed, $fail failed, $skip skipped"; else echo "total: $pass passed, $fail failed"; fi
[ "$fail" -eq 0 ]
