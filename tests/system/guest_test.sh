#!/bin/bash
# The system test's driver, inside the booted Debian 12 guest (tests/system/run_system_test.sh
# boots it; a unit of the image starts this script from the shared folder /share once
# systemd is up). It does what a field tester does with the package, as root, and writes
# one TAP-like line per check to /share/results.txt:
#   install the .deb with dpkg, configure it for the VM's devices (two vivid cameras, the
#   snd-aloop card, the recording GPIO chip), and check from outside the service: READY,
#   journald's structured events, a reload of a bad file refused while the old config runs
#   on, a camera unplugged mid-run (the fault cue felt on the motors and heard), its
#   return, the watchdog restarting a stopped process, a kill restarted, and a purge that
#   leaves nothing behind.
set -u
share=/share
results=$share/results.txt
: > "$results"
say() { echo "systemtest: $*" > /dev/console; }
pass() { echo "ok - $1" >> "$results"; say "ok - $1"; }
fail() { echo "not ok - $1${2:+ ($2)}" >> "$results"; say "not ok - $1${2:+ ($2)}"; }
check() {  # check DESCRIPTION COMMAND...: one result line for the command's status
  local what=$1
  shift
  if "$@"; then pass "$what"; else fail "$what"; fi
}
# wait_until SECONDS COMMAND...: true once the command succeeds. The deadline is ten times
# what an idle host needs: it only catches a hang (CI may run this guest beside other work).
wait_until() {
  local end=$((SECONDS + 10 * $1))
  shift
  until "$@"; do
    [ "$SECONDS" -ge "$end" ] && return 1
    sleep 0.5
  done
}
figure() { echo "figure - $*" >> "$results"; say "figure - $*"; }
prop() { systemctl show -P "$1" stepguard.service; }
# The service's journal since a mark, as JSON lines (structured fields, not text).
mark() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(mark)" 'BEGIN { printf "%.1f", b - a }'; }
events() { journalctl -u stepguard.service --since "@$1" -o json --no-pager; }
text_since() { journalctl -u stepguard.service --since "@$1" -o cat --no-pager; }
has_event() { events "$1" | grep -qE "$2"; }
has_text() { text_since "$1" | grep -qE "$2"; }

say "system state: $(systemctl is-system-running --wait)"

# --- The devices ---------------------------------------------------------------------------
modprobe vivid n_devs=2 node_types=0x1,0x1
modprobe snd-aloop
insmod "$share/gpio_recorder.ko"
udevadm settle --timeout=30
check "two vivid cameras" test -c /dev/video0 -a -c /dev/video1
check "a loopback sound card" grep -q Loopback /proc/asound/cards
# The recording chip is the only GPIO chip of this machine: the last one made.
chip_dev=$(basename "$(ls -d /dev/gpiochip* 2>/dev/null | tail -1)")
check "the recording GPIO chip ($chip_dev)" test -n "$chip_dev"

# --- What is on the system before the package ----------------------------------------------
# Every path outside the pseudo and scratch file systems, except what changes by itself
# (logs, caches, dpkg's and systemd's own databases), and the account files' contents.
snapshot() {
  find / -xdev \( -path /proc -o -path /sys -o -path /dev -o -path /run -o -path /tmp \
    -o -path /share -o -path /var/log -o -path /var/cache -o -path /var/lib/dpkg \
    -o -path /var/lib/systemd -o -path /var/tmp -o -path /etc/ld.so.cache \) -prune -o -print |
    sort
  cat /etc/passwd /etc/group /etc/shadow /etc/gshadow
}
snapshot > /tmp/before.txt

# --- Install ---------------------------------------------------------------------------------
t0=$(mark)
check "dpkg -i installs the package" dpkg -i "$share/stepguard.deb"
figure "dpkg -i took $(since "$t0") s"
check "the service user exists" id stepguard
check "the user is in video, audio and gpio" \
  bash -c 'for g in video audio gpio; do id -nG stepguard | tr " " "\n" | grep -qx $g || exit 1; done'
check "the configuration is a conffile" \
  bash -c "dpkg-query -W -f='\${Conffiles}' stepguard | grep -q /etc/stepguard/stepguard.yaml"
check "the unit is enabled" systemctl -q is-enabled stepguard.service
check "the GPIO chip belongs to group gpio (the package's udev rule)" \
  bash -c "[ \"\$(stat -c %G /dev/$chip_dev)\" = gpio ]"
check "stepguard(1) and stepguard.yaml(5) are installed" \
  test -f /usr/share/man/man1/stepguard.1.gz -a -f /usr/share/man/man5/stepguard.yaml.5.gz
# The shipped file replays no recording: the service must refuse it as a configuration
# error (exit 2, not restarted), saying which key, not loop on restarts.
wait_until 30 bash -c '[ "$(systemctl show -P ActiveState stepguard)" = failed ]'
check "the shipped configuration is refused with exit status 2" \
  bash -c '[ "$(systemctl show -P ExecMainStatus stepguard)" = 2 ]'
check "the refusal names source.path" wait_until 10 has_text "$t0" "stepguard.yaml: source.path: empty"
check "a configuration error is not restarted" bash -c '[ "$(systemctl show -P NRestarts stepguard)" = 0 ]'

# --- Configure it for the VM's rig and start -------------------------------------------------
cp "$share/vivid-calibration.yaml" /etc/stepguard/vivid-calibration.yaml
sed "s/@CHIP@/$chip_dev/" "$share/site.yaml" > /etc/stepguard/stepguard.yaml
systemctl reset-failed stepguard.service
t0=$(mark)
check "systemctl restart returns once the service is READY" systemctl restart stepguard.service
figure "start to READY=1 (systemctl restart) took $(since "$t0") s"
check "the service is active and running" \
  bash -c '[ "$(systemctl show -P ActiveState stepguard)/$(systemctl show -P SubState stepguard)" = active/running ]'
pid=$(prop MainPID)
check "it runs as the user stepguard" bash -c "[ \"\$(ps -o user= -p $pid)\" = stepguard ]"
wait_until 10 bash -c 'systemctl show -P StatusText stepguard | grep -q "frames/s"'
figure "STATUS: $(prop StatusText)"
check "STATUS= tells frames/s and the cue" \
  bash -c 'systemctl show -P StatusText stepguard | grep -qE "^[0-9.]+ frames/s, cue "'
check "journald holds the ready event with its source" wait_until 10 \
  has_event "$t0" '"MESSAGE":"ready".*"SOURCE":"/dev/video0,/dev/video1"|"SOURCE":"/dev/video0,/dev/video1".*"MESSAGE":"ready"'
wait_until 20 has_event "$t0" '"CUE":"'
check "journald holds cue events as fields (CUE=)" has_event "$t0" '"CUE":"(safe|warning|danger|unknown|fault|none)"'
figure "$(systemd-analyze security stepguard.service --no-pager | tail -1)"

# --- Reload: a bad file is refused, the old configuration runs on ----------------------------
cp /etc/stepguard/stepguard.yaml /tmp/good.yaml
line=$(grep -n '^  tilt_deg:' /tmp/good.yaml | cut -d: -f1)
sed 's/^  tilt_deg: .*/  tilt_deg: 400.0/' /tmp/good.yaml > /etc/stepguard/stepguard.yaml
t0=$(mark)
check "systemctl reload of a bad file fails" bash -c '! systemctl reload stepguard.service'
check "the reload's check names file, line, column and key" wait_until 20 \
  has_text "$t0" "^/etc/stepguard/stepguard.yaml:$line:[0-9]+: mount.tilt_deg"
# A SIGHUP straight to the service (past the unit's check): the service refuses it too.
kill -HUP "$pid"
check "the service refuses it itself, naming file, line, column and key" wait_until 20 \
  has_text "$t0" "reload refused.*/etc/stepguard/stepguard.yaml:$line:[0-9]+: mount.tilt_deg"
check "the refusal is a structured fault (FAULT=config)" has_event "$t0" '"FAULT":"config"'
check "the service kept running, same process" \
  bash -c "[ \"\$(systemctl show -P MainPID stepguard)\" = $pid ] && systemctl -q is-active stepguard"
frames_before=$(prop StatusText | sed -E 's/.*, ([0-9]+) frames.*/\1/')
frames_grew() {
  frames_after=$(prop StatusText | sed -E 's/.*, ([0-9]+) frames.*/\1/')
  [ "${frames_after:-0}" -gt "${frames_before:-0}" ]
}
wait_until 10 frames_grew
check "frames still flow on the old configuration ($frames_before, then $frames_after)" \
  test "${frames_after:-0}" -gt "${frames_before:-0}"
# A good file that changes something the journal shows: the working resolution.
sed -e '/^rectifier:/,/^[a-z]/ s/^  width_px: .*/  width_px: 160/' \
  -e '/^rectifier:/,/^[a-z]/ s/^  height_px: .*/  height_px: 90/' /tmp/good.yaml \
  > /etc/stepguard/stepguard.yaml
t0=$(mark)
check "systemctl reload of a good file succeeds" systemctl reload stepguard.service
check "a good file is reloaded" wait_until 30 has_text "$t0" "reloading the configuration"
check "and the pipeline runs on it: 160x90" wait_until 30 has_event "$t0" '"WIDTH":"160"'
check "(its height too)" has_event "$t0" '"HEIGHT":"90"'
check "and the service is ready again, same process" wait_until 30 has_event "$t0" '"MESSAGE":"ready"'
check "same process after the reload" bash -c "[ \"\$(systemctl show -P MainPID stepguard)\" = $pid ]"

# --- A camera unplugged mid-run, and back ----------------------------------------------------
# Motor edges since a mark, from the recording chip's lines in the kernel log.
edges_since() { journalctl -k --since "@$1" -o cat --no-pager | grep -c "gpio_recorder: line" || true; }
# Samples above a whisper on the loopback card's capture side over 9 s: what the user hears.
# The fault is told again every audio.fault_repeat_s (4 s), and the journal under emulation
# can show its cue after the first telling is over: 9 s holds a telling even when the
# player is woken late.
loud_samples() {
  arecord -q -D hw:Loopback,1,0 -f S16_LE -c 2 -r 22050 -d 9 -t raw 2> /dev/null |
    od -An -v -td2 -w2 | awk '$1 > 300 || $1 < -300 { n++ } END { print n + 0 }'
}
wait_until 20 has_event "$t0" '"CUE":"'
t0=$(mark)
echo vivid.0 > /sys/bus/platform/drivers/vivid/unbind
check "the lost camera is a structured fault (FAULT=camera)" wait_until 20 has_event "$t0" '"FAULT":"camera"'
check "the fault cue is raised, saying the camera is gone (FAULT_KIND=camera)" \
  wait_until 20 has_event "$t0" '"CUE":"fault".*"FAULT_KIND":"camera"|"FAULT_KIND":"camera".*"CUE":"fault"'
t_fault=$(mark)
loud=$(loud_samples)
check "the fault is heard on the sound card ($loud loud samples in 9 s)" test "$loud" -gt 2000
fault_edges=$(edges_since "$t_fault")
check "the fault is felt: the motors buzzed ($fault_edges line changes in 9 s)" test "$fault_edges" -ge 6
t_back=$(mark)
echo vivid.0 > /sys/bus/platform/drivers/vivid/bind
check "the camera's return is logged" wait_until 30 has_text "$t_back" "camera back"
check "and a cue other than the fault follows" \
  wait_until 30 has_event "$t_back" '"CUE":"(safe|warning|danger|unknown|none)"'
check "recovered in the same process" bash -c "[ \"\$(systemctl show -P MainPID stepguard)\" = $pid ]"

# --- The watchdog: a stage stuck on one frame stops the pings, and systemd restarts it -------
# One thread frozen mid-frame (tests/system/freeze_thread.c), the others running on: the
# service itself must see the stall and let the watchdog fire. A freeze that lands while
# the stage waits for a frame is, rightly, no stall: then it is tried again.
restarts=$(prop NRestarts)
stalled=no
for attempt in 1 2 3 4 5; do
  match=$(grep -lx sg-match /proc/"$pid"/task/*/comm | head -1 | cut -d/ -f5)
  t0=$(mark)
  "$share/freeze_thread" "$match" 40 > /tmp/freeze.log 2>&1 &
  freezer=$!
  # Once it holds the thread (caught running, so inside a frame), the service must tell
  # the stall within runtime.stall_s (2 s) and its own check period.
  if wait_until 15 grep -q "stopped (it was R)" /tmp/freeze.log &&
    wait_until 8 has_event "$t0" '"STAGE":"match"'; then
    stalled=yes
    break
  fi
  kill "$freezer" 2> /dev/null
  wait "$freezer" 2> /dev/null
done
figure "freeze attempts until one landed mid-frame: $attempt"
check "a stage stuck on one frame is told (FAULT=stall STAGE=match)" test $stalled = yes
check "the watchdog restarts the service whose stage stalled" wait_until 60 bash -c \
  "p=\$(systemctl show -P MainPID stepguard); [ \"\$p\" != 0 ] && [ \"\$p\" != $pid ] && systemctl -q is-active stepguard"
figure "stage frozen to a new active process: $(since "$t0") s"
check "systemd logged the watchdog timeout for the stall" \
  bash -c "journalctl -u stepguard --since @$t0 -o cat --no-pager | grep -q 'Watchdog timeout'"
check "NRestarts counted it" test "$(prop NRestarts)" -gt "$restarts"
wait "$freezer" 2> /dev/null
pid=$(prop MainPID)
wait_until 60 has_event "$t0" '"MESSAGE":"ready"'

# --- The watchdog: a process that stops altogether is restarted ------------------------------
restarts=$(prop NRestarts)
t0=$(mark)
kill -STOP "$pid"
check "a stopped process is restarted by the watchdog" wait_until 60 bash -c \
  "p=\$(systemctl show -P MainPID stepguard); [ \"\$p\" != 0 ] && [ \"\$p\" != $pid ] && systemctl -q is-active stepguard"
figure "stopped process to a new active one: $(since "$t0") s"
check "systemd logged the watchdog timeout" \
  bash -c "journalctl -u stepguard --since @$t0 -o cat --no-pager | grep -q 'Watchdog timeout'"
check "NRestarts counted it" test "$(prop NRestarts)" -gt "$restarts"
pid=$(prop MainPID)
wait_until 60 has_event "$t0" '"MESSAGE":"ready"'
t0=$(mark)
kill -KILL "$pid"
check "a killed process is restarted (Restart=on-failure)" wait_until 60 bash -c \
  "p=\$(systemctl show -P MainPID stepguard); [ \"\$p\" != 0 ] && [ \"\$p\" != $pid ] && systemctl -q is-active stepguard"
check "and is ready again" wait_until 60 has_event "$t0" '"MESSAGE":"ready"'

# --- Stop, then purge ------------------------------------------------------------------------
t0=$(mark)
check "systemctl stop stops it" systemctl stop stepguard.service
check "the motor thread ran realtime without a capability (LimitRTPRIO)" \
  wait_until 10 has_event "$t0" '"REALTIME":"yes"'
check "dpkg --purge removes the package" dpkg --purge stepguard
check "the user is gone" bash -c '! id stepguard 2>/dev/null'
check "/etc/stepguard and /var/lib/stepguard are gone" test ! -e /etc/stepguard -a ! -e /var/lib/stepguard
snapshot > /tmp/after.txt
if diff /tmp/before.txt /tmp/after.txt > /tmp/left.txt; then
  pass "purge leaves nothing behind"
else
  fail "purge leaves nothing behind" "$(grep '^[<>]' /tmp/left.txt | head -20 | tr '\n' ' ')"
fi

journalctl -u stepguard.service -o short-monotonic --no-pager > "$share/journal.txt"
echo "done" >> "$results"
say "done"
