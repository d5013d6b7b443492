#!/usr/bin/env bash
# An example program's disk fills up (issue 15, defect 6 and "faults injected"), under a file-size
# limit (ulimit -f, in KiB) so that a write fails with EFBIG:
#  1. `pkm_compare --save-network` onto an existing good network file: exit 1, the message names
#     the path and the system's reason, the old file is byte-identical and no .partial is left;
#  2. the CSV of a run: exit 1 naming the time, the file and the reason, only `.csv.partial` left.
#   example_disk_full.sh PKM_COMPARE OUT_DIR
set -u
exe="$1" out="$2"
fail() { echo "FAIL: $*"; echo "--- stderr"; cat "$out/stderr" 2>/dev/null; ls -la "$out" "$out/run" 2>/dev/null; exit 1; }
rm -rf "$out"
mkdir -p "$out"

"$exe" --duration 0.01 --out "$out/first" --save-network "$out/net.rbf" >/dev/null 2>"$out/stderr" ||
  fail "the unlimited run that saves the network: exit $?"
cp "$out/net.rbf" "$out/net.rbf.good"
size=$(stat -c %s "$out/net.rbf")
[ "$size" -gt 32768 ] || fail "the network file has $size bytes: too small for the 16-KiB limit to cut it"

# run_full WHAT ARGS...: the program under a 16-KiB file-size limit must exit 1, not be killed
# by SIGXFSZ; its stderr goes to $out/stderr.
run_full() {
  local what=$1
  shift
  (ulimit -f 16 && exec "$exe" "$@") >/dev/null 2>"$out/stderr"
  local rc=$?
  [ "$rc" -ne $((128 + 25)) ] || fail "$what: killed by SIGXFSZ (exit $rc)"
  [ "$rc" -eq 1 ] || fail "$what on a full disk: exit $rc, expected 1"
}

# 1. 16 KiB cannot hold the network's text: the save fails before the simulation starts.
run_full --save-network --duration 0.01 --out "$out/second" --save-network "$out/net.rbf"
grep -q "save_to_file: writing '[^']*net\.rbf\.partial' failed: File too large ('[^']*net\.rbf' is unchanged)" "$out/stderr" ||
  fail "the message does not name the file and the reason"
cmp -s "$out/net.rbf" "$out/net.rbf.good" || fail "the existing network file was changed"
[ ! -e "$out/net.rbf.partial" ] || fail "net.rbf.partial was left behind"

# 2. The CSV: 1 s of the PKM circle is about 400 KiB.
run_full CSV --duration 1 --network "$out/net.rbf" --out "$out/run"
grep -Eq "failed at t = [0-9.e-]+ s \(sample [0-9]+\): writing '[^']*\.csv\.partial' failed: File too large" "$out/stderr" ||
  fail "the message does not name the time, the file and the reason"
grep -q "incomplete output left in .*\.csv\.partial" "$out/stderr" || fail "the partial CSV is not reported"
for f in "$out"/run/*.csv; do
  [ ! -e "$f" ] || fail "$f exists: a partial file presented as complete"
done
echo "network file: $size bytes kept unchanged; CSV: stopped with EFBIG, only .partial left"
