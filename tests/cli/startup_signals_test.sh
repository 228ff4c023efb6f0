#!/usr/bin/env bash
# SIGTERM, SIGINT and SIGHUP at several moments of a slow start: each is a clean stop (exit
# 0, "stopping on signal" in the log) or, for SIGHUP, a reload once the service runs.
# The recording's index is made long (each camera lists ROWS rows, 400k by default), so
# that the start takes a while; the signals are sent once the process has blocked them
# (its first act, before the libraries' constructors: before that only the loader runs,
# which no program can make take signals) and
# then at later moments of the start. The verdicts hold at any speed: nothing here waits
# for a fixed time before it checks, and the deadlines only catch a hang.
#   startup_signals_test.sh STEPGUARD SCENEGEN WORK_DIR [ROWS]
set -uo pipefail
stepguard=$1 scenegen=$2 work=$3 rows=${4:-400000}
mkdir -p "$work"
passed=0 failed=0
check() {  # check NAME COMMAND...: the command must succeed
  local name=$1; shift
  if "$@"; then passed=$((passed + 1)); echo "ok   $name"; else failed=$((failed + 1)); echo "FAIL $name"; fi
}

walk=$work/walk
if [ ! -f "$walk/mav0/cam1/data.csv" ]; then
  rm -rf "$walk"
  "$scenegen" --preset curb-12cm --width 320 --height 240 --frames 20 --out "$walk" > /dev/null ||
    { echo "FAIL cannot render the walk"; exit 1; }
fi
slow=$work/slow-start
rm -rf "$slow" && cp -r "$walk" "$slow"
for cam in cam0 cam1; do
  csv=$slow/mav0/$cam/data.csv
  mapfile -t names < <(grep -v '^#' "$walk/mav0/$cam/data.csv" | cut -d, -f2)
  first=$(grep -v '^#' "$walk/mav0/$cam/data.csv" | head -1 | cut -d, -f1)
  { echo "#timestamp [ns],filename"
    awk -v n="$rows" -v t0="$first" -v k=${#names[@]} -v list="${names[*]}" \
      'BEGIN { split(list, f, " "); for (i = 0; i < n; i++) printf "%.0f,%s\n", t0 + i * 50000000, f[i % k + 1] }'
  } > "$csv"
done
printf 'source: {type: replay, path: %s, loop: true}\naudio: {enabled: false}\nhaptics: {enabled: false}\n' \
  "$slow" > "$work/slow.yaml"

# blocked PID: the process has SIGHUP, SIGINT and SIGTERM (bits 0, 1 and 14) blocked and
# its handler for them installed: stepguard's first act, before the libraries'
# constructors (liblttng-ust's blocks every signal for a moment while it starts threads:
# the mask alone would be that moment, and a signal sent then ends the process).
blocked() {
  local status
  status=$(cat "/proc/$1/status" 2> /dev/null) || return 1
  local blk cgt
  blk=$(awk '/^SigBlk:/ { print $2 }' <<< "$status")
  cgt=$(awk '/^SigCgt:/ { print $2 }' <<< "$status")
  [ -n "$blk" ] && [ -n "$cgt" ] && (( (0x$blk & 0x4003) == 0x4003 && (0x$cgt & 0x4003) == 0x4003 ))
}
source "$(dirname "$0")/until_true.sh"
alive() { kill -0 "$1" 2> /dev/null; }
# finish PID: waits for the process (a hang is killed after 120 s); its exit status in
# $status ("hung" if it had to be killed).
finish() {
  status=
  until_true 120 bash -c "! kill -0 $1 2> /dev/null" || { kill -KILL "$1"; status=hung; }
  wait "$1"
  local rc=$?
  status=${status:-$rc}
}

for verb in replay run; do
  for signal in TERM INT; do
    for delay in 0 0.05 0.2 0.5 1 2; do
      log=$work/$verb-$signal-$delay.err
      : > "$log"  # emptied first: the shell opens it for the process only once it has forked
      if [ $verb = replay ]; then
        "$stepguard" replay --loop -q "$slow" 2> "$log" &
      else
        "$stepguard" run -c "$work/slow.yaml" 2> "$log" &
      fi
      pid=$!
      until_true 60 blocked $pid
      sleep "$delay"
      kill -s $signal $pid
      finish $pid
      check "$verb: SIG$signal $delay s after the signals are blocked exits 0 (got $status)" \
        test "$status" = 0
      check "$verb: SIG$signal $delay s in is logged as a stop" grep -q "stopping on signal" "$log"
    done
  done
done

# SIGHUP during the start is a reload, deferred until the service runs; it goes on running
# and stops cleanly on SIGTERM. A SIGHUP and then a SIGTERM during the start: a stop.
for delay in 0 0.2 1; do
  log=$work/run-HUP-$delay.err
  : > "$log"
  "$stepguard" run -c "$work/slow.yaml" 2> "$log" &
  pid=$!
  until_true 60 blocked $pid
  sleep "$delay"
  kill -HUP $pid
  check "run: SIGHUP $delay s in is a reload once running" \
    until_true 120 grep -q "reloading the configuration" "$log"
  check "run: SIGHUP $delay s in: the service runs on" alive $pid
  check "run: after the reload the pipeline starts again" \
    until_true 120 bash -c "[ \$(grep -c 'pipeline ready' '$log') -ge 2 ]"
  kill -TERM $pid
  finish $pid
  check "run: SIGTERM after the reload exits 0 (got $status)" test "$status" = 0
done
log=$work/run-HUP-TERM.err
: > "$log"
"$stepguard" run -c "$work/slow.yaml" 2> "$log" &
pid=$!
until_true 60 blocked $pid
kill -HUP $pid
kill -TERM $pid
finish $pid
check "run: SIGHUP then SIGTERM during the start exits 0 (got $status)" test "$status" = 0
check "run: and is logged as a stop" grep -q "stopping on signal" "$log"

# record takes them the same way: stopped at once, it closes a recording with no pairs.
for signal in TERM INT; do
  for delay in 0 0.5; do
    log=$work/record-$signal-$delay.err
    : > "$log"
    rm -rf "$work/rec-$signal"
    "$stepguard" record "$work/rec-$signal" --set source.path="$slow" 2> "$log" &
    pid=$!
    until_true 60 blocked $pid
    sleep "$delay"
    kill -s $signal $pid
    finish $pid
    check "record: SIG$signal $delay s into the start exits 0 (got $status)" test "$status" = 0
  done
done

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
