#!/bin/sh
# `cmake --install` into a prefix, the prefix moved elsewhere, and the moved binary simulates
# the thr scene, whose pelvis it reads from <moved prefix>/share/tofnav/data (not from the
# data folder the build was configured with).
#   install_test.sh CMAKE BUILD_DIR SCRATCH_DIR
set -eu
cmake=$1 build=$2 scratch=$3
rm -rf "$scratch"
mkdir -p "$scratch"
"$cmake" --install "$build" --prefix "$scratch/prefix" > "$scratch/install.log"
mv "$scratch/prefix" "$scratch/moved"
exe="$scratch/moved/bin/tofnav"
test -x "$exe" || { echo "no $exe after the install"; exit 1; }
for f in right/RightHip2_cpd.vtk left/LeftHip2_cpd.vtk sacrum/Sacrum2_cpd.vtk LICENSE.txt; do
  test -f "$scratch/moved/share/tofnav/data/pelvis-atlas-jhu/$f" || { echo "not installed: $f"; exit 1; }
done
"$exe" -v simulate --scene thr --frames 1 --supersampling 1 --no-color -o "$scratch/rec" \
  > "$scratch/simulate.log" 2>&1 || { cat "$scratch/simulate.log"; exit 1; }
grep -q "shared data in $scratch/moved/share/tofnav/data" "$scratch/simulate.log" ||
  { echo "the moved binary did not use its own data:"; cat "$scratch/simulate.log"; exit 1; }
test -f "$scratch/rec/recording.json" || { echo "no recording written"; exit 1; }
"$exe" --help | grep -q "Exit codes" || { echo "the installed binary's --help"; exit 1; }
echo "installed, moved, simulated from $scratch/moved/share/tofnav/data"
