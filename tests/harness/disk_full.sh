#!/usr/bin/env bash
# The CSV's disk fills up (issue 15): under a file-size limit (ulimit -f, 64 KiB) `daectl run`
# must end with exit 1 and a message naming the sample's time, the file and the system's reason
# (EFBIG, "File too large"), not be killed by SIGXFSZ, and leave only `<name>.csv.partial`: no
# `<name>.csv` and no metrics.csv that would look like a complete run.
#   disk_full.sh DAECTL SCENARIO NAME OUT_DIR
set -u
daectl="$1" scenario="$2" name="$3" out="$4"
fail() { echo "FAIL: $*"; echo "--- stderr"; cat "$out.stderr" 2>/dev/null; ls -la "$out/run" 2>/dev/null; exit 1; }
rm -rf "$out" "$out.stderr"
mkdir -p "$out"
# 64 KiB holds resolved.toml and the CSV's first 64-KiB buffer, not 5 s of samples.
(ulimit -f 64 && exec "$daectl" run "$scenario" --out "$out/run" --set duration_s=5) >/dev/null 2>"$out.stderr"
rc=$?
[ "$rc" -ne $((128 + 25)) ] || fail "killed by SIGXFSZ (exit $rc)"
[ "$rc" -eq 1 ] || fail "exit status $rc, expected 1"
grep -Eq "the observer failed at t = [0-9.e-]+ s \(sample [0-9]+\): writing '[^']*$name\.csv\.partial' failed: File too large" \
  "$out.stderr" || fail "the message does not name the time, the file and the reason"
grep -q "incomplete output left in .*$name\.csv\.partial" "$out.stderr" || fail "the partial CSV is not reported"
[ -s "$out/run/$name.csv.partial" ] || fail "no $name.csv.partial"
[ ! -e "$out/run/$name.csv" ] || fail "$name.csv exists: a partial file presented as complete"
[ ! -e "$out/run/metrics.csv" ] || fail "metrics.csv exists after a failed run"
size=$(stat -c %s "$out/run/$name.csv.partial")
[ "$size" -le 65536 ] || fail "$name.csv.partial has $size bytes, more than the 64-KiB limit"
t=$(grep -Eo "the observer failed at t = [0-9.e-]+" "$out.stderr" | grep -Eo "[0-9.e-]+$")
echo "disk full at t = $t s: exit 1, the file and EFBIG named, only $name.csv.partial ($size bytes) left"
