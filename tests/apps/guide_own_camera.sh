#!/bin/sh
# Runs docs/guide-own-camera.md as written: its ```sh blocks, in order, in one shell, in an
# empty folder, with the built tofnav on the PATH; then checks what the guide says comes out.
#   guide_own_camera.sh TOFNAV GUIDE.md SCRATCH_DIR
set -eu
exe=$1 guide=$2 scratch=$3
rm -rf "$scratch"
mkdir -p "$scratch/bin" "$scratch/work"
ln -s "$exe" "$scratch/bin/tofnav"
awk '/^```sh$/ {inside = 1; next} /^```$/ {inside = 0; next} inside' "$guide" > "$scratch/guide.sh"
test -s "$scratch/guide.sh" || { echo "no sh blocks in $guide"; exit 1; }
cd "$scratch/work"
PATH="$scratch/bin:$PATH" sh -eu "$scratch/guide.sh" > ../guide.out 2>&1 ||
  { echo "the guide failed:"; tail -30 ../guide.out; exit 1; }
# The intrinsics against the simulated camera's own (its recording.json).
python3 - <<'PY'
import json
fit = json.load(open("intrinsics-fit.json"))["camera"]
true = json.load(open("sim-board/recording.json"))["depth_camera"]
for k in ("fx", "fy", "cx", "cy"):
    err = abs(fit[k] - true[k]) / true[k]
    print(f"{k}: fitted {fit[k]:.2f}, true {true[k]:.2f} ({100 * err:.3f} %)")
    assert err < 0.005, k
inspect = json.load(open("scene-inspect.json"))
assert inspect["frames"]["read"] == 6 and inspect["frames"]["damaged"] == 0, inspect["frames"]
assert abs(inspect["cameras"]["depth"]["fx"] - fit["fx"]) < 1e-9
lines = [json.loads(l) for l in open("scene-track.jsonl")]
assert len(lines) == 6, len(lines)
rig = json.load(open("rig.json"))
assert rig["format"] == "tofnav-rig-calibration", rig.get("format")
print("guide followed: intrinsics, distance correction, 6 PNG frames tracked")
PY
