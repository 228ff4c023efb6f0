#!/usr/bin/env bash
# The rig checking its own eyes (issue 25), as a user meets it:
#   - a recording whose frames stop changing is the camera's fault within 1 s, and no frame
#     after that reads as safe;
#   - `calibrate check` on a recording replayed through a calibration file that is 1 px off
#     measures the offset and corrects it, and one 3 px off is "calibration check needed";
#   - the fault table (`calibrate check --faults`) prints every case.
#   calibration_health_test.sh STEPGUARD SCENEGEN WORK_DIR GENERATED_DIR [TABLE]
# TABLE "no" leaves the fault table out (the sanitizers' builds: 24 replays of pure,
# single-threaded code their unit tests already cover).
set -uo pipefail
stepguard=$1 scenegen=$2 work=$3 generated=$4 table=${5:-yes}
mkdir -p "$work" "$generated"
passed=0 failed=0
check() {  # check NAME COMMAND...: the command must succeed
  local name=$1; shift
  if "$@"; then passed=$((passed + 1)); echo "ok   $name"; else failed=$((failed + 1)); echo "FAIL $name"; fi
}

# 3.5 s of walking on a flat floor with the rig's motion and its IMU.
walk=$generated/flat-floor-walking-320x240-70
if [ ! -f "$walk/labels.csv" ]; then
  "$scenegen" --preset flat-floor-walking --width 320 --height 240 --frames 70 \
    --out "$walk.partial-$$" >/dev/null &&
    rm -rf "$walk" && mv "$walk.partial-$$" "$walk"
fi
check "the walk has an IMU" test -s "$walk/mav0/imu0/data.csv"

# The cameras freeze at frame 40 (2 s): every later image is frame 40's, bit for bit.
frozen=$work/frozen
rm -rf "$frozen" && cp -r "$walk" "$frozen"
for cam in cam0 cam1; do
  files=($(grep -v '^#' "$frozen/mav0/$cam/data.csv" | cut -d, -f2 | tr -d '\r'))
  for ((i = 41; i < ${#files[@]}; i++)); do
    cp "$frozen/mav0/$cam/data/${files[40]}" "$frozen/mav0/$cam/data/${files[$i]}"
  done
done
"$stepguard" replay --fast --json "$work/frozen.jsonl" "$frozen" > "$work/frozen.txt" 2> "$work/frozen.err"
check "replay of the frozen recording exits 0" test $? -eq 0
t_freeze=$(grep -v '^#' "$frozen/mav0/cam0/data.csv" | sed -n 41p | cut -d, -f1)
t_told=$(grep -m1 '"frozen":true' "$work/frozen.jsonl" | sed 's/.*"t_ns":\([0-9]*\).*/\1/')
check "the frozen camera is found" test -n "$t_told"
if [ -n "$t_told" ]; then
  delay_ms=$(( (t_told - t_freeze) / 1000000 ))
  echo "     frozen at frame 40, told ${delay_ms} ms later"
  check "within 1 s of the freeze" test "$delay_ms" -le 1000
  check "no frame after it reads safe" bash -c "awk -F'\"t_ns\":' '{split(\$2, a, \",\"); if (a[1] >= $t_told) print}' '$work/frozen.jsonl' | grep -q '\"state\":\"safe\"'; test \$? -ne 0"
fi
check "the console tells the camera frozen" grep -q "FAULT       camera frozen" "$work/frozen.txt"
check "frames before the freeze read safe" grep -q '"frame":30,"state":"safe"' "$work/frozen.jsonl"

# The same walk through a calibration file whose right camera's principal point is 1 px
# (then 3 px) too high: the rows come out that far apart.
for offset in 1 3; do
  drifted=$work/drifted-$offset
  rm -rf "$drifted" && cp -r "$walk" "$drifted"
  awk -v offset="$offset" '/^intrinsics:/ {
      match($0, /\[[^]]*\]/); split(substr($0, RSTART + 1, RLENGTH - 2), v, ", *")
      printf "intrinsics: [%s, %s, %s, %.10g]\n", v[1], v[2], v[3], v[4] - offset; next
    } { print }' "$walk/mav0/cam1/sensor.yaml" > "$drifted/mav0/cam1/sensor.yaml"
  "$stepguard" calibrate check "$drifted" > "$work/check-$offset.txt" 2> "$work/check-$offset.err"
  check "calibrate check exits 0 ($offset px)" test $? -eq 0
done
cat "$work/check-1.txt" | tail -3
check "1 px: corrected" grep -q "verdict: corrected" "$work/check-1.txt"
check "1 px: measured within 0.2 px" \
  bash -c "grep 'verdict:' '$work/check-1.txt' | sed 's/.*up to \([0-9.]*\) px.*/\1/' | awk '{exit !(\$1 > 0.8 && \$1 < 1.2)}'"
check "3 px: calibration check needed" grep -q "verdict: check-needed" "$work/check-3.txt"
"$stepguard" replay --fast "$work/drifted-3" > "$work/drifted-3.txt" 2>/dev/null
check "3 px: the user is told" grep -q "FAULT       calibration check needed" "$work/drifted-3.txt"
check "3 px: and no danger before" bash -c "! grep -q DANGER '$work/drifted-3.txt'"
"$stepguard" replay --fast "$work/drifted-1" > "$work/drifted-1.txt" 2>/dev/null
check "1 px: the corrected walk is safe throughout" bash -c "! grep -qE 'DANGER|WARNING|FAULT' '$work/drifted-1.txt'"

# The service keeps its correction between runs (state.row_correction_file; under systemd,
# $STATE_DIRECTORY/row-correction.yaml), and the next run starts from it.
kept=$work/row-correction.yaml
rm -f "$kept"
printf 'source: {type: replay, path: "%s", realtime: false}\naudio: {enabled: false}\nhaptics: {enabled: false}\nstate: {row_correction_file: "%s"}\n' \
  "$work/drifted-1" "$kept" > "$work/service.yaml"
"$stepguard" run -c "$work/service.yaml" > /dev/null 2> "$work/run-1.log"
check "run on the 1 px walk exits 0" test $? -eq 0
check "the run kept its correction" grep -q "row correction kept" "$work/run-1.log"
check "the kept correction is about 1 px" \
  bash -c "grep '^shift_px:' '$kept' | awk '{exit !(\$2 > 0.8 && \$2 < 1.2)}'"
"$stepguard" run -c "$work/service.yaml" > /dev/null 2> "$work/run-2.log"
check "the next run starts from it" grep -q "row correction restored" "$work/run-2.log"
"$stepguard" run -c "$work/service.yaml" --set source.path="$work/drifted-3" > /dev/null \
  2> "$work/run-3.log"
check "a correction kept for another calibration is not applied" \
  grep -q "row correction not restored: .*kept for another calibration" "$work/run-3.log"
check "the journal says calibration check needed" grep -q "CALIBRATION=check-needed" "$work/run-3.log"

if [ "$table" = yes ]; then
  # The fault table on the walk's first 30 frames: 24 replays, which the sanitizers' builds
  # make slow (scripts/calibration-faults prints it on whole walks).
  short=$work/short
  rm -rf "$short" && cp -r "$walk" "$short"
  for cam in cam0 cam1; do
    head -31 "$walk/mav0/$cam/data.csv" > "$short/mav0/$cam/data.csv"
  done
  "$stepguard" calibrate check --faults "$short" > "$work/faults.txt" 2> "$work/faults.err"
  cat "$work/faults.txt"
  check "the fault table has every case" test "$(grep -cE '^  (none|vertical|rotation|focal)' "$work/faults.txt")" -eq 12
  check "the calibration as it is: ok" grep -qE '^  none .* ok$' "$work/faults.txt"
  check "1 px off: ok" grep -qE '^  vertical 1.00 px .* ok$' "$work/faults.txt"
fi

echo "calibration_health: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
