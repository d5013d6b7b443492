#!/usr/bin/env bash
# Compiler launcher that logs each translation unit's wall time, CPU time and peak memory.
#
#   cmake -S . -B build-timed -DCMAKE_CXX_COMPILER_LAUNCHER="$PWD/scripts/time-compile.sh;$PWD/build-timed/compile-times.tsv"
#   cmake --build build-timed -j2
#   sort -t$'\t' -k1,1 -rn build-timed/compile-times.tsv | head
#
# Appends "seconds<TAB>peak_MiB<TAB>source<TAB>cpu_seconds" per compiler call: wall time, peak
# memory, the source file (or "-" for a link or precompiled header) and user + system CPU time.
# CPU time barely depends on what else the machine runs, wall time does: compare CPU times
# between builds. Peak memory and CPU time need /usr/bin/time (Debian package `time`); without
# it those columns read "-". The compiler's exit status is kept.
set -u
log="$1"
shift
source_file="-"
previous=""
for arg in "$@"; do
  if [[ "$previous" == "-c" ]]; then source_file="$arg"; fi
  previous="$arg"
done
start=$(date +%s.%N)
if [[ -x /usr/bin/time ]]; then
  stats=$(mktemp)
  /usr/bin/time -f "%M %U %S" -o "$stats" "$@"
  status=$?
  read -r peak_kib user_s system_s < <(tail -n 1 "$stats")
  rm -f "$stats"
  peak_mib=$(( ${peak_kib:-0} / 1024 ))
  cpu_s=$(awk -v u="${user_s:-0}" -v s="${system_s:-0}" 'BEGIN { printf "%.2f", u + s }')
else
  "$@"
  status=$?
  peak_mib="-"
  cpu_s="-"
fi
end=$(date +%s.%N)
awk -v s="$start" -v e="$end" -v m="$peak_mib" -v f="$source_file" -v c="$cpu_s" \
  'BEGIN { printf "%.2f\t%s\t%s\t%s\n", e - s, m, f, c }' >> "$log"
exit "$status"
