#!/usr/bin/env bash
# The direction of the dependencies, checked on the includes (docs/design.md): each folder
# includes only the folders below it. The pipeline's stages know nothing of devices, files,
# YAML or systemd; stereo and ground know nothing of each other or of the hazards; the
# service never uses the offline tools (only main, which dispatches the verbs, does).
# Every file of pipeline/ sits in its stage's folder.
#   check_layers.sh SOURCE_DIR
set -uo pipefail
cd "$1" || exit 2
# FOLDER: the folders its files may include (their own always)
rules=(
  "pipeline/geometry:"
  "pipeline/stereo:pipeline/geometry"
  "pipeline/health:pipeline/geometry"
  "pipeline/ground:pipeline/geometry"
  "pipeline/hazards:pipeline/health pipeline/ground pipeline/geometry"
  "pipeline/calibration:pipeline/stereo pipeline/ground pipeline/geometry"
  "pipeline/evaluation:pipeline/hazards pipeline/ground pipeline/geometry"
  "pipeline/runtime:pipeline/stereo pipeline/health pipeline/ground pipeline/hazards pipeline/geometry"
  "alerts:pipeline"
  "drivers:alerts pipeline"
  "config:drivers alerts pipeline"
  "daemon/tools:daemon config drivers alerts pipeline"
  "daemon:config drivers alerts pipeline"
)
failed=0
for rule in "${rules[@]}"; do
  folder=${rule%%:*}
  allowed="$folder ${rule#*:}"
  while IFS= read -r -d '' file; do
    [ "$file" = daemon/main.cpp ] && continue  # dispatches the verbs: it may include all
    # The folder of each project header the file includes.
    while IFS= read -r header; do
      ok=0
      for a in $allowed; do
        case $header in "$a"/*) ok=1 ;; esac
      done
      # A file of daemon/ including daemon/tools/ matched "daemon" above: refused here.
      if [ "$folder" = daemon ] && [[ $header == daemon/tools/* ]]; then ok=0; fi
      if [ $ok -eq 0 ]; then
        echo "$file includes $header: $folder may include only ${allowed// /, }"
        failed=1
      fi
    done < <(sed -n 's/^#include "\(\(pipeline\|alerts\|drivers\|config\|daemon\|tools\)\/[^"]*\)".*/\1/p' "$file")
  done < <(find "$folder" -maxdepth 1 -type f \( -name '*.h' -o -name '*.cpp' \) -print0)
done
stray=$(find pipeline -maxdepth 1 -type f ! -name CMakeLists.txt)
if [ -n "$stray" ]; then
  echo "outside a stage's folder of pipeline/: $stray"
  failed=1
fi
[ $failed -eq 0 ] && echo "check_layers: every include goes down the layers"
exit $failed
