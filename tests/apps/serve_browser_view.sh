#!/usr/bin/env sh
# The browser view of a real `tofnav serve` in headless Chromium (tests/browser/view_test.mjs):
# the whole simulated thr recording served at its own rate, then 2 s of lingering (values stale,
# then lost). Usage: serve_browser_view.sh TOFNAV NODE VIEW_TEST SCRATCH
set -eu
exe=$1 node=$2 view_test=$3 scratch=$4
mkdir -p "$scratch"
rec="$scratch/thr"
if [ ! -f "$rec/recording.json" ]; then
  "$exe" simulate --scene thr --supersampling 1 --no-color --overwrite -o "$rec" >/dev/null 2>&1
fi
rm -f "$scratch"/session.db*
exec "$node" "$view_test" --artefacts "$scratch" --patience-ms 40000 --overall-ms 150000 -- \
  "$exe" serve "$rec" --speed 1 --linger 2 --igtl-port 0 --http-port 0 \
  --session "$scratch/session.db"
