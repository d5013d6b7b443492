# Sourced by the plot tests (plot_smoke.sh, plot_studies.sh, plot_bad_database.sh): sets $python
# to the first python3 that imports matplotlib, numpy and sqlite3 (the one first on PATH may be a
# pyenv or venv interpreter without Debian's python3-* packages), or exits 77, ctest's "skipped",
# saying what is missing. $1: the test's name, for the message.
python=""
for candidate in python3 /usr/bin/python3 /usr/local/bin/python3; do
  if command -v "$candidate" >/dev/null 2>&1 && "$candidate" -c 'import matplotlib, numpy, sqlite3' >/dev/null 2>&1; then
    python=$candidate
    break
  fi
done
if [[ -z "$python" ]]; then
  echo "$1: no python3 with matplotlib, numpy and sqlite3 (apt-get install python3-matplotlib python3-numpy): skipped"
  exit 77
fi
