# Numbered steps with their share of the expected total, the time left, a log per step and a
# file of times; sourced by experiments/reproduce.sh, which defines the steps:
#   steps() { step KEY COMMAND...; ...; }   then   progress_run steps
# The expected times are the last run's (results/timings.json), and for the steps it lacks those
# of experiments/setup/reference_timings.json (a whole run on 2 cores). results/timings.json is
# rewritten after every step, so a report written by the last step reads the steps before it.
progress_times=results/timings.json
progress_reference=experiments/setup/reference_timings.json
progress_logs=results/logs
progress_setup_steps="deps configure build"  # not counted in the run's speed (see below)

_progress_mode=count
_progress_keys=()
_progress_took=()    # seconds of each finished step, in order (its key: _progress_keys[i])
_progress_status=()  # "ok" or "failed (exit N)", likewise
declare -A _progress_expected=()

step() {
  local key=$1
  shift
  if [ "$_progress_mode" = count ]; then
    _progress_keys+=("$key")
    return 0
  fi
  _progress_step "$key" "$@"
}

# Reads the seconds of each step of a timings file (one step per line, as written below).
_progress_read() {
  local line re='"key": "([A-Za-z0-9_]+)", "seconds": ([0-9]+)'
  while IFS= read -r line; do
    if [[ $line =~ $re ]]; then _progress_expected[${BASH_REMATCH[1]}]=${BASH_REMATCH[2]}; fi
  done <"$1"
}

_progress_min() { printf '%d min %02d s' $(($1 / 60)) $(($1 % 60)); }

_progress_write() {
  local tmp="$progress_times.tmp" total=0 i n=${#_progress_took[@]}
  for i in "${!_progress_took[@]}"; do total=$((total + _progress_took[i])); done
  {
    printf '{\n  "what": "%s",\n' "wall-clock seconds of each step of experiments/reproduce.sh on \
this machine (not reproducible)"
    printf '  "expected_from": "%s",\n  "steps_total": %d,\n' "$_progress_source" \
      "${#_progress_keys[@]}"
    printf '  "seconds_total": %d,\n  "steps": [\n' "$total"
    for i in "${!_progress_took[@]}"; do
      printf '    {"step": %d, "key": "%s", "seconds": %d, "status": "%s"}%s\n' $((i + 1)) \
        "${_progress_keys[$i]}" "${_progress_took[$i]}" "${_progress_status[$i]}" \
        "$([ "$i" -lt $((n - 1)) ] && echo ,)"
    done
    printf '  ]\n}\n'
  } >"$tmp"
  mv -f "$tmp" "$progress_times"
}

_progress_step() {
  local key=$1
  shift
  _progress_i=$((_progress_i + 1))
  local n=${#_progress_keys[@]} i=$_progress_i
  local log
  log=$(printf '%s/%02d_%s.log' "$progress_logs" "$i" "$key")
  # The expected time of this step and of the steps left (this one included), scaled by how this
  # run compares with the expectation so far.
  local expected=${_progress_expected[$key]:-} left=0 j k
  for ((j = i - 1; j < n; ++j)); do
    k=${_progress_keys[$j]}
    left=$((left + ${_progress_expected[$k]:-0}))
  done
  local elapsed=$((SECONDS - _progress_start)) text
  if [ "$_progress_total" -gt 0 ] && [ -n "$expected" ]; then
    # The speed of this run against the expectation, over the steps that are not set-up (a first
    # build takes minutes, an incremental one seconds).
    if [ "$_progress_scale_expected" -ge 60 ]; then
      left=$((left * _progress_scale_actual / _progress_scale_expected))
    fi
    text=$(printf '%d %% of the expected total; %d %% done, about %s left' \
      $((100 * expected / _progress_total)) $((100 * _progress_expected_done / _progress_total)) \
      "$(_progress_min "$left")")
  else
    text="no expected time for this step; $(_progress_min "$elapsed") so far"
  fi
  echo "== [$i/$n] $key ($text)"
  local t0=$SECONDS rc
  set +e
  "$@" 2>&1 | tee "$log"
  rc=${PIPESTATUS[0]}
  set -e
  local took=$((SECONDS - t0)) status=ok
  [ "$rc" -eq 0 ] || status="failed (exit $rc)"
  _progress_took+=("$took")
  _progress_status+=("$status")
  _progress_expected_done=$((_progress_expected_done + ${expected:-$took}))
  if [ -n "$expected" ] && [[ ! " $progress_setup_steps " =~ " $key " ]]; then
    _progress_scale_expected=$((_progress_scale_expected + expected))
    _progress_scale_actual=$((_progress_scale_actual + took))
  fi
  _progress_write
  if [ "$rc" -ne 0 ]; then
    echo "pkmlab reproduce: step $i/$n '$key' failed (exit $rc) after $(_progress_min "$took");" \
      "its output: $log; the times so far: $progress_times" >&2
    exit "$rc"
  fi
}

# progress_run FUNCTION: counts FUNCTION's steps, then runs them; at the end prints the slowest
# steps and the total.
progress_run() {
  "$1"
  # The reference first, the last run over it (a step the last run did not reach keeps the
  # reference's time).
  _progress_source=none
  if [ -f "$progress_reference" ]; then
    _progress_read "$progress_reference"
    _progress_source=$progress_reference
  fi
  if [ -f "$progress_times" ]; then
    _progress_read "$progress_times"
    _progress_source=$progress_times
  fi
  _progress_total=0
  local k
  for k in "${_progress_keys[@]}"; do
    _progress_total=$((_progress_total + ${_progress_expected[$k]:-0}))
  done
  mkdir -p "$progress_logs"
  _progress_mode=run
  _progress_i=0
  _progress_expected_done=0
  _progress_scale_expected=0
  _progress_scale_actual=0
  _progress_start=$SECONDS
  "$1"
  local total=$((SECONDS - _progress_start))
  echo "== pkmlab reproduce: ${#_progress_keys[@]} steps in $(_progress_min "$total") (expected" \
    "$(_progress_min "$_progress_total") from $_progress_source); the slowest:"
  local i
  for i in "${!_progress_took[@]}"; do
    printf '%6d s  %s\n' "${_progress_took[$i]}" "${_progress_keys[$i]}"
  done | sort -rn | head -8
  echo "   each step's time: $progress_times; its output: $progress_logs/"
}
