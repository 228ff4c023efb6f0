# Sourced by the CLI tests. until_true SECONDS COMMAND...: polls COMMAND every 10 ms; false
# if SECONDS pass first. Deadlines only catch a hang: nothing checks after a fixed sleep.
until_true() {
  local deadline=$((SECONDS + $1))
  shift
  until "$@"; do
    [ $SECONDS -lt $deadline ] || return 1
    sleep 0.01
  done
}
