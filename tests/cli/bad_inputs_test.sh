#!/usr/bin/env bash
# The binary on inputs an adversarial user gives it (issue 24): a calibration that is no
# geometry, files that are too large or no files at all, writes that fail, option values
# out of range. None may read as "safe", hang, exhaust memory, or exit 0 having written
# nothing.
#   bad_inputs_test.sh STEPGUARD SCENEGEN SOURCE_DIR WORK_DIR GENERATED_DIR
set -uo pipefail
stepguard=$1 scenegen=$2 source_dir=$3 work=$4 generated=$5
mkdir -p "$work" "$generated"
passed=0 failed=0
check() {  # check NAME COMMAND...: the command must succeed
  local name=$1; shift
  if "$@"; then passed=$((passed + 1)); echo "ok   $name"; else failed=$((failed + 1)); echo "FAIL $name"; return 1; fi
}
has() {  # has FILE TEXT: FILE holds TEXT (fixed string); shows FILE when not
  grep -qF -- "$2" "$1" || { echo "--- $1:"; cat "$1"; return 1; }
}
# full COMMAND...: runs it on a disk that is full (no byte may be written to a file: the
# shell's file size limit, its signal ignored so that a write fails with EFBIG). Its
# stderr, through a pipe, goes to $work/full.err; its exit status is returned.
full() {
  local out
  out=$( (trap '' XFSZ; ulimit -f 0; "$@" 2>&1 > /dev/null; echo "rc=$?") )
  printf '%s\n' "$out" | sed '$d' > "$work/full.err"
  local rc=${out##*rc=}
  return "$rc"
}

walk=$generated/curb-12cm-320x240-100-bad-inputs
if [ ! -f "$walk/labels.csv" ]; then
  "$scenegen" --preset curb-12cm --width 320 --height 240 --frames 100 \
    --out "$walk.partial-$$" > /dev/null && rm -rf "$walk" && mv "$walk.partial-$$" "$walk"
fi
copy() {  # copy NAME: a fresh copy of the walk at $work/NAME
  rm -rf "${work:?}/$1" && cp -r "$walk" "$work/$1"
}
"$stepguard" replay --fast -q --json "$work/sound.jsonl" "$walk" 2> /dev/null
check "the sound walk replays, and warns of its curb" grep -q '"state":"danger"' "$work/sound.jsonl"

# ---- A calibration that is no geometry is refused, by file, line and key.
copy nan-cx
sed -i 's/^intrinsics: \[\([^,]*\), \([^,]*\), [^,]*,/intrinsics: [\1, \2, .nan,/' \
  "$work"/nan-cx/mav0/cam*/sensor.yaml
"$stepguard" replay --fast --json "$work/nan-cx.jsonl" "$work/nan-cx" > "$work/nan-cx.out" 2> "$work/nan-cx.err"
check "a NaN principal point: the replay fails" test $? -ne 0
check "  naming file, line, column and key" \
  has "$work/nan-cx.err" "nan-cx/mav0/cam0/sensor.yaml:18:24: intrinsics: '.nan' is not a finite number"
check "  and gives no frame at all" test ! -s "$work/nan-cx.jsonl"
printf 'source:\n  path: %s\n' "$work/nan-cx" > "$work/nan-cx.yaml"
"$stepguard" check-config --service "$work/nan-cx.yaml" > /dev/null 2> "$work/nan-cx-check.err"
check "  check-config --service refuses it" test $? -ne 0
check "  by the same words" has "$work/nan-cx-check.err" "intrinsics: '.nan' is not a finite number"

copy nan-d1
sed -i 's/^distortion_coefficients: \[[^,]*,/distortion_coefficients: [.nan,/' \
  "$work/nan-d1/mav0/cam1/sensor.yaml"
"$stepguard" replay --fast -q "$work/nan-d1" 2> "$work/nan-d1.err"
check "NaN distortion of cam1 is refused, not taken for a rectified rig" \
  has "$work/nan-d1.err" "cam1/sensor.yaml:20:27: distortion_coefficients: '.nan' is not a finite number"
copy doubled-r
sed -i '/^  data: \[1.0, 0.0, 0.0, 0.12,/,/^         0.0, 0.0, 0.0, 1.0\]/{s/1\.0, 0\.0, 0\.0, 0\.12/2.0, 0.0, 0.0, 0.12/;s/0\.0, 1\.0, 0\.0, 0\.0,/0.0, 2.0, 0.0, 0.0,/;s/0\.0, 0\.0, 1\.0, 0\.0,/0.0, 0.0, 2.0, 0.0,/}' \
  "$work/doubled-r/mav0/cam1/sensor.yaml"
"$stepguard" replay --fast -q "$work/doubled-r" 2> "$work/doubled-r.err"
check "a T_BS whose rotation is 2I is refused" \
  has "$work/doubled-r.err" "T_BS: its rotation part is not a rotation"
copy mirrored
sed -i 's/^         0\.0, 1\.0, 0\.0, 0\.0,/         0.0, -1.0, 0.0, 0.0,/' "$work/mirrored/mav0/cam1/sensor.yaml"
"$stepguard" replay --fast -q "$work/mirrored" 2> "$work/mirrored.err"
check "a reflection is refused as one, not reported as a dark frame" \
  has "$work/mirrored.err" "its determinant is -1"
copy nan-pose
sed -i 's/^  data: \[1.0, 0.0, 0.0, 0.12,/  data: [1.0, 0.0, 0.0, .inf,/' "$work/nan-pose/mav0/cam1/sensor.yaml"
"$stepguard" replay --fast -q "$work/nan-pose" 2> "$work/nan-pose.err"
check "an infinite T_BS is named by file and key, not by an OpenCV assertion" \
  has "$work/nan-pose.err" "cam1/sensor.yaml:9:25: data: '.inf' is not a finite number"
"$stepguard" calibrate stereo "$source_dir/../shared/data/calib/opencv-chessboard" --square-mm 25 \
  --write "$work/rig.yaml" > /dev/null 2>&1
check "calibrate stereo writes a calibration file" test -s "$work/rig.yaml"
sed 's/^   data: \[ \([^,]*\), \([^,]*\), [^,]*,/   data: [ \1, \2, .nan,/' "$work/rig.yaml" > "$work/nan-rig.yaml"
"$stepguard" replay --fast -q --calibration "$work/nan-rig.yaml" "$walk" 2> "$work/nan-rig.err"
check "a calibration file with a NaN in K1 is refused by key" has "$work/nan-rig.err" "K1: K(0,2) is nan"

# ---- Reads are bounded, and what is no regular file is refused by name.
timeout 20 "$stepguard" check-config /dev/zero 2> "$work/zero.err"
check "-c /dev/zero is refused at once (exit 2)" test $? -eq 2
check "  as a device" has "$work/zero.err" "/dev/zero: cannot read: is a character device"
{ echo "mount:"; echo "  tilt_deg: 35"; head -c 2000000 /dev/zero | tr '\0' '#'; echo; } > "$work/huge.yaml"
"$stepguard" check-config "$work/huge.yaml" 2> "$work/huge.err"
check "a config of 2 MB is refused by its size" has "$work/huge.err" "above the 1048576 bytes this kind of file may hold"
rm -f "$work/fifo.yaml" && mkfifo "$work/fifo.yaml"
timeout 20 "$stepguard" check-config "$work/fifo.yaml" 2> "$work/fifo.err"
check "a FIFO as the config is refused, not waited on (exit 2)" test $? -eq 2
check "  as a FIFO" has "$work/fifo.err" "is a FIFO, not a regular file"

copy odd-frames
frames=("$work"/odd-frames/mav0/cam0/data/*.png)
rm "${frames[3]}" && mkdir "${frames[3]}"
rm "${frames[5]}" && mkfifo "${frames[5]}"
# A PNG whose header declares 16384x16384 (its pixels would take 256 MB).
printf '\x89\x50\x4e\x47\x0d\x0a\x1a\x0a\x00\x00\x00\x0d\x49\x48\x44\x52\x00\x00\x40\x00\x00\x00\x40\x00\x08\x00\x00\x00\x00\x8c\xa3\x4f\x58\x00\x00\x00\x0c\x49\x44\x41\x54\x78\x9c\x63\x60\xa0\x0c\x00\x00\x00\x40\x00\x01\xb7\x34\x7c\xef\x00\x00\x00\x00\x49\x45\x4e\x44\xae\x42\x60\x82' \
  > "${frames[7]}"
head -c 20000000 /dev/zero > "${frames[9]}"
timeout 120 "$stepguard" replay --fast -q --set recording.on_bad_frame=skip \
  --json "$work/odd.jsonl" "$work/odd-frames" 2> "$work/odd.err"
check "odd image files are skipped (on_bad_frame: skip) and the replay ends, exit 0" test $? -eq 0
check "  a directory named like an image, by name" \
  has "$work/odd.err" "${frames[3]} ($work/odd-frames/mav0/cam0/data.csv row 5, frame 3): is a directory, not a regular file (frame skipped)"
check "  a FIFO, without waiting on it" has "$work/odd.err" "${frames[5]##*/} ($work/odd-frames/mav0/cam0/data.csv row 7, frame 5): is a FIFO"
check "  a 16384x16384 PNG, from its header" \
  has "$work/odd.err" "frame 7): cannot decode the image: image is 16384x16384, expected 320x240 (frame skipped)"
check "  a 20 MB file, from its size" has "$work/odd.err" "frame 9): is 20000000 bytes, above the"
check "  every other frame is replayed" test "$(wc -l < "$work/odd.jsonl")" -eq 96
"$stepguard" replay --fast -q "$work/odd-frames" 2> "$work/odd-fail.err"
check "  and with on_bad_frame: fail, the first ends the replay" \
  has "$work/odd-fail.err" "frame 3): is a directory"

copy bom
sed -i '1s/^/\xEF\xBB\xBF/' "$work"/bom/mav0/cam*/data.csv
"$stepguard" replay --fast -q --json "$work/bom.jsonl" "$work/bom" 2> "$work/bom.err"
check "a data.csv that begins with a UTF-8 byte order mark replays" \
  test "$(wc -l < "$work/bom.jsonl")" -eq 100
copy nul-name
printf '1700000000000000000,a\0b.png\n' >> "$work/nul-name/mav0/cam0/data.csv"
"$stepguard" replay --fast -q "$work/nul-name" 2> "$work/nul-name.err"
check "a NUL byte in a file name is refused by row, the message whole" \
  has "$work/nul-name.err" "cam0/data.csv:102: the file name holds a control character (byte 0)"

# ---- Writes are checked: a full disk is an error, and leaves no file.
full "$stepguard" calibrate mount --write "$work/mount-full.yaml" "$walk"
check "calibrate mount --write to a full disk fails" test $? -ne 0
check "  naming the file" has "$work/full.err" "$work/mount-full.yaml: cannot write"
check "  and leaves no file" test ! -e "$work/mount-full.yaml"
full "$stepguard" calibrate stereo "$source_dir/../shared/data/calib/opencv-chessboard" \
  --square-mm 25 --write "$work/rig-full.yaml"
check "calibrate stereo --write to a full disk fails, naming the file" \
  has "$work/full.err" "$work/rig-full.yaml: cannot write"
check "  and leaves no file" test ! -e "$work/rig-full.yaml"
full "$stepguard" replay --fast -q --json "$work/full.jsonl" "$walk"
check "replay --json to a full disk fails" test $? -ne 0
check "  and leaves no file" test ! -e "$work/full.jsonl"
"$stepguard" replay --fast -q --json /dev/full "$walk" 2> "$work/dev-full.err"
check "replay --json /dev/full fails, naming it" has "$work/dev-full.err" "/dev/full: cannot write"
full "$stepguard" eval --json "$work/eval-full.json" "$walk"
check "eval --json to a full disk fails" test $? -ne 0

# ---- Option values out of range are refused by option, exit 2.
for option in "--camera-height -1" "--camera-height 0" "--camera-height nan" "--tilt nan" \
  "--width 0" "--width -1"; do
  # shellcheck disable=SC2086  # the option and its value, two words
  "$stepguard" replay --fast -q $option "$walk" 2> "$work/option.err"
  check "replay $option exits 2" test $? -eq 2
  check "  naming ${option% *}" has "$work/option.err" "${option% *}: '${option#* }' is not a number in"
done
timeout 60 "$stepguard" bench --audio-cues -1 "$walk" 2> "$work/cues.err"  # once 2^64-1 cues
check "bench --audio-cues -1 exits 2" test $? -eq 2
"$stepguard" frobnicate 2> "$work/verb.err"
check "an unknown verb exits 2" test $? -eq 2
check "  naming it" has "$work/verb.err" "'frobnicate' is no verb"

# ---- The rest.
copy no-labels
printf '#timestamp [ns],frame,label\n' > "$work/no-labels/labels.csv"
"$stepguard" eval "$work/no-labels" > "$work/no-labels.out" 2> "$work/no-labels.err"
check "eval of a recording without labels fails" test $? -ne 0
check "  and prints no NaN score" bash -c "! grep -q nan '$work/no-labels.out'"
check "  naming labels.csv" has "$work/no-labels.err" "no-labels/labels.csv: labels none of"
printf 'mount:\n  tilt_deg: !!float 35\n' > "$work/tagged.yaml"
check "a value tagged !!float is the number" "$stepguard" check-config "$work/tagged.yaml"
printf 'mount:\n  tilt_deg: !!str 35\n' > "$work/tagged-str.yaml"
"$stepguard" check-config "$work/tagged-str.yaml" 2> "$work/tagged-str.err"
check "  and one tagged !!str a string" has "$work/tagged-str.err" 'got the string "35"'
copy late
rm -rf "$work/late/mav0/imu0"
for csv in "$work"/late/mav0/cam*/data.csv; do  # 5 s of frames, 11 s before 2^63 ns: 2 passes
  awk -F, '/^#/{print; next} {printf "9223372%012.0f,%s\n", 26e9 + NR * 50000000, $2}' \
    "$csv" > "$csv.new" && mv "$csv.new" "$csv"
done
timeout 120 "$stepguard" replay --fast -q --loop --json "$work/late.jsonl" "$work/late" 2> "$work/late.err"
check "--loop on timestamps near 2^63 ends instead of overflowing, exit 0" test $? -eq 0
check "  saying why" has "$work/late.err" "the next loop's timestamps would pass 2^63 ns"

echo "bad_inputs: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
