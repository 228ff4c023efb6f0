#!/usr/bin/env bash
# End-to-end checks of the stepguard binary as a user runs it: verbs, exit codes, error
# messages, the per-frame JSON log and clean shutdown on SIGINT/SIGTERM.
#   cli_test.sh STEPGUARD SCENEGEN SOURCE_DIR WORK_DIR GENERATED_DIR
set -uo pipefail
stepguard=$1 scenegen=$2 source_dir=$3 work=$4 generated=$5
mkdir -p "$work"
passed=0 failed=0
check() {  # check NAME COMMAND...: the command must succeed
  local name=$1; shift
  if "$@"; then passed=$((passed + 1)); echo "ok   $name"; else failed=$((failed + 1)); echo "FAIL $name"; return 1; fi
}

# The walks (PNG views, as a user's recording has) are rendered into the generated walks'
# cache (tests/CMakeLists.txt), once for every build: the sanitizer builds' scene
# generator, instrumented, is several times slower.
mkdir -p "$generated"
walk=$generated/curb-12cm-320x240-100
if [ ! -f "$walk/labels.csv" ] || [ ! -f "$walk/depth.txt" ]; then
  "$scenegen" --preset curb-12cm --width 320 --height 240 --frames 100 --tum-rgbd \
    --out "$walk.partial-$$" >/dev/null &&
    rm -rf "$walk" && mv "$walk.partial-$$" "$walk"
fi

for verb in run replay record check-config bench eval train; do
  check "$verb --help" bash -c "'$stepguard' $verb --help | grep -q Usage"
done

check "shipped config is valid" "$stepguard" check-config "$source_dir/config/stepguard.yaml"
check "shipped config is the declared defaults" \
  bash -c "diff <('$stepguard' check-config --print-defaults) '$source_dir/config/stepguard.yaml'"

check "--version is the project's" bash -c "'$stepguard' --version | grep -qx 'stepguard [0-9.]*'"
check "the manual page is the rendered one" \
  bash -c "diff <('$stepguard' check-config --print-man) '$source_dir/docs/stepguard.yaml.5'"
check "the data flow diagram is the rendered one (scripts/render-config)" \
  bash -c "diff <(dot -Tsvg '$source_dir/docs/dataflow.dot') '$source_dir/docs/dataflow.svg'"

# The shipped file replays no recording: the service refuses it as a configuration error
# (exit 2: systemd does not restart it), by key; live cameras need a calibration.
"$stepguard" run -c "$source_dir/config/stepguard.yaml" 2> "$work/unconfigured.err"
check "run on the shipped file exits 2" test $? -eq 2
check "run on the shipped file names source.path" \
  grep -q "config/stepguard.yaml: source.path: empty, and source.type replay" "$work/unconfigured.err"
"$stepguard" check-config --service "$source_dir/config/stepguard.yaml" 2> "$work/service-check.err"
check "check-config --service refuses what run refuses (exit 2)" test $? -eq 2
check "and names source.path" grep -q "source.path: empty" "$work/service-check.err"
"$stepguard" run -c "$source_dir/config/stepguard.yaml" --set source.type=v4l2 \
  2> "$work/uncalibrated.err"
check "live cameras without a calibration exit 2" test $? -eq 2
check "and name source.calibration_file" \
  grep -q "source.calibration_file: empty, and live cameras" "$work/uncalibrated.err"

printf 'mount:\n  tilt_deg: 120\n  hieght_m: 1\n' > "$work/bad.yaml"
"$stepguard" check-config "$work/bad.yaml" 2> "$work/bad.err"
check "bad config exits 2" test $? -eq 2
check "bad config names file:line:column and key" grep -q "bad.yaml:2:13: mount.tilt_deg" "$work/bad.err"
check "unknown key is named" grep -q "bad.yaml:3:3: mount.hieght_m" "$work/bad.err"

"$stepguard" replay --fast --json "$work/frames.jsonl" -q "$walk" 2> "$work/replay.err"
check "replay --fast exits 0" test $? -eq 0
frames=$(grep -vc '^#' "$walk/labels.csv")
check "one JSON line per frame" test "$(wc -l < "$work/frames.jsonl")" -eq "$frames"
check "JSON lines carry the fields" grep -q '"t_ns":1600000000000000000,"frame":0,"state":"safe"' "$work/frames.jsonl"
check "JSON reports danger near the curb" grep -q '"state":"danger"' "$work/frames.jsonl"
check "JSON has latency" grep -q '"latency_ms":' "$work/frames.jsonl"

"$stepguard" replay --fast "$walk" > "$work/cues.txt" 2>/dev/null
check "console shows the danger cue" grep -q "DANGER" "$work/cues.txt"

"$stepguard" replay --fast --set mount.tilt_deg=95 "$walk" 2> "$work/override.err"
check "bad --set exits 2" test $? -eq 2
check "bad --set is named" grep -q "command line: mount.tilt_deg" "$work/override.err"

"$stepguard" replay --fast "$work/nowhere" 2>/dev/null
check "missing recording is an error" test $? -ne 0

# The same walk as a depth camera's TUM RGB-D sequence: the rendered camera's intrinsics
# (the preset's 1000 px at 640x480, halved), and the same warnings.
depth_only=$work/curb-12cm-depth
rm -rf "$depth_only" && mkdir -p "$depth_only" &&
  cp -r "$walk/depth" "$walk/depth.txt" "$walk/rgb" "$walk/rgb.txt" "$depth_only/"
"$stepguard" replay --fast --json "$work/depth.jsonl" -q --set depth.width_px=320 \
  --set depth.height_px=240 --set depth.focal_px=500 --set depth.cx_px=159.5 \
  --set depth.cy_px=119.5 "$depth_only" 2> "$work/depth.err"
check "replay of a TUM RGB-D sequence exits 0" test $? -eq 0
check "one JSON line per depth frame" test "$(wc -l < "$work/depth.jsonl")" -eq "$frames"
check "the depth camera sees the curb" grep -q '"state":"danger"' "$work/depth.jsonl"
check "the depth camera is safe where the walk is" \
  bash -c "head -1 '$work/depth.jsonl' | grep -q '\"state\":\"safe\"'"
"$stepguard" replay --fast -q "$depth_only" 2> "$work/depth-size.err"
check "depth frames of another size than the intrinsics are refused" test $? -ne 0
check "the refusal names the depth keys" grep -q "depth.width_px and depth.height_px" "$work/depth-size.err"

"$stepguard" eval --json "$work/eval.json" "$walk" > "$work/eval.txt" 2>&1
check "eval exits 0" test $? -eq 0
check "eval prints the paper's measures" grep -q "danger vs others   ACC" "$work/eval.txt"
check "eval prints the confusion matrix" grep -q "label       unknown     safe  warning   danger" "$work/eval.txt"
check "eval writes JSON per scene" grep -q '"scenes":\[{"name":"curb-12cm-320x240-100"' "$work/eval.json"
printf '#timestamp [ns],frame,label\n1600000000000000000,0,stairs\n' > "$work/bad-labels.csv"
mkdir -p "$work/bad-labelled" && cp -r "$walk/mav0" "$work/bad-labelled/" 2>/dev/null
cp "$work/bad-labels.csv" "$work/bad-labelled/labels.csv"
"$stepguard" eval "$work/bad-labelled" > /dev/null 2> "$work/bad-labels.err"
check "a bad label names file and row" grep -q "bad-labelled/labels.csv:2: label 'stairs'" "$work/bad-labels.err"

tsukuba=$source_dir/../shared/data/middlebury/tsukuba
"$stepguard" eval --pair "$tsukuba/scene1.row3.col3.ppm,$tsukuba/scene1.row3.col4.ppm,$tsukuba/truedisp.row3.col3.pgm,16" \
  > "$work/pair.txt" 2>&1
check "eval --pair scores a real Middlebury pair" grep -q "all ground truth:  bad1 0.0[0-9]* *bad2 0.0" "$work/pair.txt"
check "eval --pair says how the guided matcher searched it" grep -q "guided-bm over the whole range" "$work/pair.txt"
"$stepguard" eval --pair "$tsukuba/scene1.row3.col3.ppm,$tsukuba/scene1.row3.col4.ppm,$tsukuba/truedisp.row3.col3.pgm,16" \
  --json "$work/pair.json" --write-disparity "$work/pair-disparity" > /dev/null 2>&1
check "eval --pair --json writes the pair's figures" grep -q '"pairs":\[{"name":"tsukuba/scene1.row3.col3.ppm",.*"bad2":0\.0' "$work/pair.json"
# The PNG's IHDR: bit depth 16 (byte 24), colour type 0, grey (byte 25).
check "eval --write-disparity writes a 16-bit grey PNG" \
  test "$(od -An -tu1 -j24 -N2 "$work/pair-disparity/tsukuba-scene1.row3.col3-disparity.png" | tr -s ' ')" = " 16 0"
"$stepguard" eval --impaired "curb/target/ideal=$walk" --matrix-resolution 160x120 > "$work/matrix.txt" 2> /dev/null
check "eval --impaired prints the robustness matrix" grep -q "^robustness matrix at 160x120" "$work/matrix.txt"
check "with the cell's recall, false danger and unknown share" \
  grep -Eq "^  curb +\| ideal [01]\.[0-9]{3} / [0-9]+\.[0-9] / [0-9]+\.[0-9]" "$work/matrix.txt"
"$stepguard" eval --pair "a.png,b.png" 2> "$work/pair.err"
check "a malformed --pair exits 2" test $? -eq 2

other=$generated/curb-18cm-320x240-100
if [ ! -f "$other/labels.csv" ]; then
  "$scenegen" --preset curb-18cm --width 320 --height 240 --frames 100 --out "$other.partial-$$" >/dev/null &&
    rm -rf "$other" && mv "$other.partial-$$" "$other"
fi
"$stepguard" train --write "$work/trained.yaml" "$walk" "$other" > "$work/train.txt" 2>&1
check "train exits 0" test $? -eq 0
check "train reports cross-validated figures" grep -q "cross-validated, mean +- standard error" "$work/train.txt"
check "train writes an overlay" grep -q "t_gl_margin_m:" "$work/trained.yaml"
check "the overlay layers over a config" "$stepguard" replay --fast -q -c "$source_dir/config/stepguard.yaml" -c "$work/trained.yaml" "$walk"
"$stepguard" train "$walk" > /dev/null 2>&1
check "train needs two scenes" test $? -eq 2
"$stepguard" eval --group "curbs=$walk,$other" --json "$work/groups.json" > "$work/groups.txt" 2>&1
check "eval reports per group" grep -q "group curbs: 2 scenes" "$work/groups.txt"
check "eval JSON carries the groups" grep -q '"groups":\[{"name":"curbs"' "$work/groups.json"
"$stepguard" train --group "curbs=$walk,$other" > "$work/train-groups.txt" 2>&1
"$stepguard" eval --resolution 160x120 --resolution 51x38 "$walk" > "$work/resolution.txt" 2>/dev/null
check "the resolution study has a row per resolution" \
  test "$(grep -cE '^ *(160x120|51x38) ' "$work/resolution.txt")" -eq 2
check "train cross-validates inside a group" grep -q "group curbs: leave-one-scene-out" "$work/train-groups.txt"

# Audio through real ALSA into a file PCM (ALSA_CONFIG_PATH points at this test's config).
rm -f "$work/cli.raw"
printf 'pcm.cli_capture {\n type file\n slave.pcm { type null }\n file "%s"\n format "raw"\n}\n' \
  "$work/cli.raw" > "$work/asound.conf"
ALSA_CONFIG_PATH="$work/asound.conf" "$stepguard" replay --audio --set audio.device=cli_capture \
  -q "$walk" 2> "$work/audio.err"
check "replay --audio exits 0" test $? -eq 0
# 100 frames at 20 fps: about 5 s of 22050 Hz stereo S16 (88200 bytes/s).
# The null PCM under the file never blocks, so a player woken late on a loaded machine
# writes less than the walk's length: that the stream reached the device is the verdict.
check "replay --audio streams into the device" \
  test "$(stat -c %s "$work/cli.raw" 2>/dev/null || echo 0)" -gt 0
check "the audio path logs its cue-to-sound latency" grep -q "audio stopped (SOUNDS=[1-9]" "$work/audio.err"
ALSA_CONFIG_PATH="$work/asound.conf" "$stepguard" replay --fast --audio \
  --set audio.device=no_such_pcm -q "$walk" 2> "$work/no-audio.err"
check "a missing audio device does not stop the service" test $? -eq 0
check "a missing audio device is an error naming it" \
  grep -q "error: audio device no_such_pcm: cannot open" "$work/no-audio.err"

# Haptics: no GPIO chip exists in this container (the system-test VM has one); the errors
# a user meets must still be clear.
"$stepguard" replay --fast --haptics -q "$walk" 2> "$work/no-motors.err"
check "haptics without motor lines runs on" test $? -eq 0
check "haptics without motor lines says so" grep -q "no motor line configured" "$work/no-motors.err"
"$stepguard" replay --fast --haptics --set haptics.left_line=3 --set haptics.chip=stepguard-no-chip \
  -q "$walk" 2> "$work/no-chip.err"
check "a missing GPIO chip is a startup error" test $? -eq 1
check "a missing GPIO chip is named" \
  grep -q "haptics: GPIO chip stepguard-no-chip: cannot open" "$work/no-chip.err"

"$stepguard" bench --frames 5 --paced-frames 0 --haptic-cues 4 --set haptics.left_line=1 \
  --set haptics.chip=stepguard-no-chip "$walk" > /dev/null 2> "$work/bench-haptics.err"
check "bench --haptic-cues names a missing chip" \
  grep -q "bench: haptics: GPIO chip stepguard-no-chip: cannot open" "$work/bench-haptics.err"

"$stepguard" bench "$walk" --stages --frames 8 --resolution 160x120 --engine guided-bm \
  --engine opencv-bm > "$work/bench-stages.out" 2> "$work/bench-stages.err"
check "bench --stages exits 0" test $? -eq 0
check "bench --stages prints a row per engine" \
  bash -c "sed '/^$/q' '$work/bench-stages.out' | grep -c '^ 160x120  *\(guided-bm\|opencv-bm\) ' | grep -qx 2"
check "bench --stages prints each engine's headroom against the budgets" \
  bash -c "sed '1,/^headroom/d' '$work/bench-stages.out' | grep -c '^ 160x120  *\(guided-bm\|opencv-bm\) .* -$' | grep -qx 2"
"$stepguard" bench "$walk" --stages --frames 8 --resolution 160x120 --engine guided-bm \
  --board-factor 1 > "$work/bench-budget.out" 2>&1
# Whether the stages fit depends on this machine's speed and load: the verdict is printed
# (ok, or the stages over), and the exit status agrees with it.
budget_status=$?
check "bench --stages --board-factor 1 prints a verdict per engine" \
  grep -qE '^ 160x120  *guided-bm .* (ok|over: .*)$' "$work/bench-budget.out"
check "bench --stages --board-factor 1: the exit status follows the verdict" \
  test "$budget_status" -eq "$(grep -qE '^ 160x120  *guided-bm .* ok$' "$work/bench-budget.out" && echo 0 || echo 1)"
"$stepguard" bench "$walk" --stages --frames 8 --resolution 160x120 --engine guided-bm \
  --board-factor 1000000 > "$work/bench-over.out" 2>&1
check "bench --stages: a board a million times slower is over budget, exit 1" test $? -eq 1
check "bench --stages names the stages over budget" \
  grep -q '^ 160x120  *guided-bm .* over: rectify, match' "$work/bench-over.out"
check "bench --stages: the guided matcher searches part of the range" \
  awk '$2 == "guided-bm" { exit !($3 > 0.1 && $3 < 0.9) }' "$work/bench-stages.out"
"$stepguard" bench "$walk" --stages --engine no-such-matcher > /dev/null 2>&1
check "bench --stages refuses an unknown engine" test $? -ne 0

broken=$work/broken
rm -rf "$broken" && cp -r "$walk" "$broken"
victim=$(sed -n 12p "$broken/mav0/cam1/data.csv" | cut -d, -f2)
echo "garbage" > "$broken/mav0/cam1/data/$victim"
"$stepguard" replay --fast -q "$broken" 2> "$work/broken.err"
check "broken image fails the replay" test $? -eq 1
check "broken image names file, row and frame" \
  grep -q "cam1/data/$victim (.*cam1/data.csv row 12, frame 10): cannot decode" "$work/broken.err"
"$stepguard" replay --fast -q --set recording.on_bad_frame=skip --json "$work/skip.jsonl" \
  "$broken" 2> "$work/skip.err"
check "skip policy goes on" test $? -eq 0
check "skip policy loses only that frame" test "$(wc -l < "$work/skip.jsonl")" -eq $((frames - 1))

source "$(dirname "$0")/until_true.sh"
# Signals once the service runs (tests/cli/startup_signals_test.sh sends them during the
# start): a clean stop, logged.
for signal in INT TERM; do
  # Emptied first: the shell opens the file for the replay only after it has forked, and
  # the last replay's "ready" must not be taken for this one's (a signal sent before the
  # process runs kills it: exit 143).
  : > "$work/signal.err"
  "$stepguard" replay --loop -q "$walk" 2> "$work/signal.err" &
  pid=$!
  check "SIG$signal: the replay gets ready" until_true 120 grep -q "info: ready (" "$work/signal.err"
  kill -s $signal $pid
  start=$SECONDS
  # A hang detector, not a speed test: within the 90 s systemd gives a service to stop.
  until_true 90 bash -c "! kill -0 $pid 2> /dev/null" || kill -KILL $pid
  wait $pid
  status=$?
  check "SIG$signal exits 0 (exit status $status)" test $status -eq 0 ||
    sed 's/^/  | /' "$work/signal.err"
  check "SIG$signal stops within 90 s ($((SECONDS - start)) s)" test $((SECONDS - start)) -lt 90
  check "SIG$signal is logged" grep -q "stopping on signal" "$work/signal.err"
done

# record: a replayed walk recorded at full speed (every pair kept), then replayed: the same
# decisions, frame for frame, as the original gave.
rm -rf "$work/recorded"
"$stepguard" record "$work/recorded" --set source.path="$walk" --set source.realtime=false \
  2> "$work/record.err"
check "record exits 0" test $? -eq 0
check "record writes every pair" \
  test "$(grep -vc '^#' "$work/recorded/mav0/cam0/data.csv")" -eq "$frames"
check "record writes a PNG per row" \
  test "$(ls "$work/recorded/mav0/cam1/data" | wc -l)" -eq "$frames"
check "record logs its counts" grep -q "recording closed (.*WRITTEN=$frames DROPPED=0" "$work/record.err"
"$stepguard" replay --fast --json "$work/recorded.jsonl" -q "$work/recorded" 2> /dev/null
decisions() { grep -o '"t_ns":[0-9]*,"frame":[0-9]*,"state":"[a-z]*"\|"cue":"[a-z]*"' "$1"; }
check "a recording replays to the same decisions, frame for frame" \
  diff <(decisions "$work/frames.jsonl") <(decisions "$work/recorded.jsonl")
"$stepguard" replay --fast -q --calibration "$work/recorded/calibration.yaml" "$work/recorded" 2> /dev/null
check "a recording's calibration.yaml is a calibration the replay reads" test $? -eq 0
# A replayed recording's IMU rows within the recorded time are copied beside the images.
rm -rf "$work/with-imu" "$work/recorded-imu" && cp -r "$walk" "$work/with-imu"
mkdir -p "$work/with-imu/mav0/imu0"
printf '#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n1600000000010000000,0.1,0.2,0.3,0.0,9.81,0.5\n1600000002000000000,0.1,0.2,0.3,0.0,9.81,0.5\n1600000090000000000,0.1,0.2,0.3,0.0,9.81,0.5\n' \
  > "$work/with-imu/mav0/imu0/data.csv"
# The IMU sits turned on the rig (x forward, y left, z up: camera axes -y,-z,x).
printf 'sensor_type: imu\nT_BS:\n  cols: 4\n  rows: 4\n  data: [0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0, 0, 0, 0, 1]\n' \
  > "$work/with-imu/mav0/imu0/sensor.yaml"
"$stepguard" record "$work/recorded-imu" --set source.path="$work/with-imu" \
  --set source.realtime=false 2> /dev/null
check "record copies the IMU rows of the recorded time" \
  test "$(grep -vc '^#' "$work/recorded-imu/mav0/imu0/data.csv")" -eq 2
check "record keeps how the IMU sits (imu0/sensor.yaml's T_BS)" \
  grep -q 'data: \[0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0, 0, 0, 0, 1\]' \
  "$work/recorded-imu/mav0/imu0/sensor.yaml"
# Paced like a camera and cut short by SIGINT: every queued pair is written, every row has
# its images, and the cut recording replays.
rm -rf "$work/cut"
: > "$work/cut.err"
"$stepguard" record "$work/cut" --set source.path="$walk" 2> "$work/cut.err" &
pid=$!
rows() {  # rows N: the cut recording's data.csv has more than N rows (none before it exists)
  local n
  n=$(grep -vc '^#' "$work/cut/mav0/cam0/data.csv" 2> /dev/null)
  [ "${n:-0}" -gt "$1" ]
}
check "record writes pairs while it runs" until_true 120 rows 5
kill -INT $pid
wait $pid
check "record stops cleanly on SIGINT" test $? -eq 0
cut_rows=$(grep -vc '^#' "$work/cut/mav0/cam0/data.csv")
check "a cut recording has pairs (${cut_rows})" test "$cut_rows" -gt 5
check "a cut recording has an image for every row" \
  test "$(ls "$work/cut/mav0/cam0/data" | wc -l)" -eq "$cut_rows"
"$stepguard" replay --fast -q "$work/cut" 2> /dev/null
check "a cut recording replays" test $? -eq 0
"$stepguard" record "$work/nowhere-rec" --set source.path="$work/nowhere" 2> "$work/record-bad.err"
check "record of a missing recording is an error" test $? -ne 0

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
