#!/usr/bin/env bash
# The evaluation report as a person sees it: `stepguard eval --report` on generated walks,
# the page opened in headless Chromium (Debian's chromium), which runs the page's own check
# that every plot, curve and image rendered, and a screenshot kept for a person to look at.
#   report_test.sh STEPGUARD SCENEGEN SOURCE_DIR WORK_DIR GENERATED_DIR
set -uo pipefail
stepguard=$1 scenegen=$2 source_dir=$3 work=$4 generated=$5
mkdir -p "$work"
passed=0 failed=0
check() {  # check NAME COMMAND...: the command must succeed
  local name=$1; shift
  if "$@"; then passed=$((passed + 1)); echo "ok   $name"; else failed=$((failed + 1)); echo "FAIL $name"; fi
}

# Rendered into the generated walks' cache once for every build (as tests/cli/cli_test.sh
# does): the ASan build's instrumented scene generator is several times slower.
walks=()
mkdir -p "$generated"
for preset in curb-12cm stairs-down; do
  walk=$generated/$preset-320x240-100
  if [ ! -f "$walk/labels.csv" ]; then
    "$scenegen" --preset $preset --width 320 --height 240 --frames 100 --out "$walk.partial-$$" >/dev/null &&
      rm -rf "$walk" && mv "$walk.partial-$$" "$walk"
  fi
  walks+=("$walk")
done

# Chromium as the machine notes say it must run as root here: no sandbox, no GPU, none of
# its background connections, a fresh profile each time.
browse() {  # browse ARGS... PAGE
  local profile
  profile=$(mktemp -d "$work/chromium-profile.XXXXXX")
  timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --user-data-dir="$profile" "$@" 2>>"$work/chromium.err"
  local status=$?
  rm -rf "$profile"
  return $status
}

check "chromium is installed (scripts/deps)" command -v chromium

# T_Gl 15 cm below the floor is deeper than the 12 cm curb: its dangers are missed, so the
# page has worst frames to show.
report=$work/report
rm -rf "$report"
tsukuba=$source_dir/../shared/data/middlebury/tsukuba
"$stepguard" eval --group "curbs=${walks[0]}" --group "stairs=${walks[1]}" \
  --pair "$tsukuba/scene1.row3.col3.ppm,$tsukuba/scene1.row3.col4.ppm,$tsukuba/truedisp.row3.col3.pgm,16" \
  --resolution 160x120 --resolution 102x76 --set dropoff.t_gl_margin_m=0.15 \
  --report "$report" > "$work/eval.txt" 2> "$work/eval.err"
check "eval --report exits 0" test $? -eq 0
check "the curves describe the classifier's own decisions" \
  bash -c "! grep -q 'decided otherwise than Algorithm 2' '$work/eval.err'"
check "eval names the page" grep -q "^report: $report/index.html" "$work/eval.txt"
page=$report/index.html
check "the page is self-contained (no external reference)" \
  bash -c "! grep -qE '(src|href)=\"(https?:|//)|<link |<script src' '$page'"
# With the resolution study, each resolution is a line on the curves, as in the paper.
check "the page has the ROC areas" grep -q "160x120 (AUC [01]\.[0-9]*)" "$page"
check "the page has average precision" grep -q "102x76 (AP [01]\.[0-9]*)" "$page"
check "the page has the resolution study" grep -q "Measures against resolution" "$page"
check "the page scores the matcher on the real Middlebury pair" \
  grep -qE "<td>tsukuba/scene1.row3.col3.ppm</td><td>384x288</td><td>0\.0[0-9]*</td>" "$page"
check "the missed curb is among the worst frames" \
  grep -q "curb-12cm-320x240-100</b> frame [0-9]*<br>label danger, decided <b>warning" "$page"

browse --virtual-time-budget=10000 --dump-dom "file://$page" > "$work/dom.html"
check "chromium renders the page" test -s "$work/dom.html"
check "every plot, curve and image rendered (the page's own check)" \
  grep -q 'id="page-check" data-ok="true"' "$work/dom.html"
# 4 plots for each binary problem and 2 for the resolution study.
check "ten plots drawn" grep -q "Page check: 10 of 10 plots drawn" "$work/dom.html"
check "at least one worst-frame image decoded" \
  grep -qE "[1-9][0-9]* of [1-9][0-9]* images decoded" "$work/dom.html"
grep -o 'Page check: [0-9][^<]*' "$work/dom.html"

browse --hide-scrollbars --window-size=1200,4400 --screenshot="$report/screenshot.png" "file://$page"
check "a screenshot is written" test "$(stat -c %s "$report/screenshot.png" 2>/dev/null || echo 0)" -gt 50000

"$stepguard" eval --report "$work/plain" "${walks[0]}" > /dev/null 2>&1
check "without --resolution the page says how to add the study" \
  grep -q "Not run: add <code>--resolution WxH</code>" "$work/plain/index.html"
"$stepguard" eval --report /proc/stepguard-report "${walks[0]}" > /dev/null 2> "$work/unwritable.err"
check "an unwritable report folder is an error" test $? -eq 1
check "the error names the page" grep -q "/proc/stepguard-report/index.html: cannot write" "$work/unwritable.err"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
