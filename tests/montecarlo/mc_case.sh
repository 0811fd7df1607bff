#!/usr/bin/env bash
# One Monte-Carlo command test: mc_case.sh PKMLAB CASE [MPIEXEC]. Small studies (16 trials of
# the default study file, no robust design, no figures) to stay within seconds.
set -u
pkmlab=$1
case_name=$2
mpiexec=${3:-mpirun}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL [$case_name]: $*"; exit 1; }
study=experiments/configs/montecarlo_default.toml
mc() { "$pkmlab" montecarlo --config "$study" --trials 16 --no-robust-design --no-figures "$@"; }

case "$case_name" in
  jobs)
    mc --jobs 1 --out "$tmp/j1" >/dev/null || fail "--jobs 1 failed"
    mc --jobs 2 --out "$tmp/j2" >/dev/null || fail "--jobs 2 failed"
    rows=$(($(wc -l < "$tmp/j1/trials.csv") - 1))
    [ "$rows" -eq 48 ] || fail "expected 16 trials x 3 controllers = 48 rows, got $rows"
    for j in j2; do
      cmp "$tmp/j1/trials.csv" "$tmp/$j/trials.csv" || fail "trials.csv differs for $j"
      cmp "$tmp/j1/summary.json" "$tmp/$j/summary.json" || fail "summary.json differs for $j"
    done
    grep -q '"seed": 20090630' "$tmp/j1/run.json" || fail "run.json lacks the seed"
    if grep -qiE 'nan|inf' "$tmp/j1/trials.csv"; then fail "non-finite value in trials.csv"; fi
    # More threads than trials, and another seed: other trials.
    "$pkmlab" montecarlo --config "$study" --trials 2 --no-robust-design --no-figures --jobs 3 \
      --seed 7 --out "$tmp/s7" >/dev/null || fail "--seed 7 failed"
    head -n 7 "$tmp/j1/trials.csv" | cmp -s - "$tmp/s7/trials.csv" && fail "--seed changes nothing"
    # Any trial replays alone, to the same row.
    "$pkmlab" montecarlo --config "$study" --replay 5 --out "$tmp/rp" > "$tmp/replay.log" \
      || fail "--replay failed"
    sed -n 's/^ *row: //p' "$tmp/replay.log" | cmp - <(grep '^5,' "$tmp/j1/trials.csv") \
      || fail "--replay 5 does not give trial 5's rows"
    [ -f "$tmp/rp/replay/trial_5/pbrc.csv" ] || fail "--replay wrote no time series"
    echo "ok [$case_name]: identical for --jobs 1 and 2, and --replay"
    ;;
  mpi)
    mc --jobs 1 --out "$tmp/one" >/dev/null || fail "single process failed"
    "$mpiexec" --allow-run-as-root --oversubscribe -np 2 "$pkmlab" montecarlo --config "$study" \
      --trials 16 --no-robust-design --no-figures --jobs 1 --out "$tmp/two" >"$tmp/mpi.log" 2>&1 \
      || fail "mpirun -np 2 failed: $(cat "$tmp/mpi.log")"
    grep -q "on 2 rank(s)" "$tmp/mpi.log" || fail "not run on 2 ranks: $(cat "$tmp/mpi.log")"
    cmp "$tmp/one/trials.csv" "$tmp/two/trials.csv" || fail "trials.csv differs for 2 ranks"
    cmp "$tmp/one/summary.json" "$tmp/two/summary.json" || fail "summary.json differs"
    echo "ok [$case_name]: 2 MPI ranks give the single process's bytes"
    ;;
  resume)
    mc --jobs 2 --out "$tmp/full" >/dev/null || fail "uninterrupted run failed"
    # A run stopped after 7 trials, then killed in the middle of writing a row.
    mc --jobs 2 --out "$tmp/cut" --stop-after-trials 7 >/dev/null 2>&1
    [ $? -eq 4 ] || fail "--stop-after-trials should exit 4"
    [ ! -f "$tmp/cut/summary.json" ] || fail "a stopped run wrote a summary"
    printf '7,idc,ok,,,,3.9' >> "$tmp/cut/trials.csv"
    mc --jobs 1 --out "$tmp/cut" --resume > "$tmp/resume.log" || fail "--resume failed"
    grep -q "7 of 16 trials done" "$tmp/resume.log" || fail "did not resume at 7: $(cat "$tmp/resume.log")"
    cmp "$tmp/full/trials.csv" "$tmp/cut/trials.csv" || fail "resumed trials.csv differs"
    cmp "$tmp/full/summary.json" "$tmp/cut/summary.json" || fail "resumed summary differs"
    # A complete file truncated in the middle of a line (of trial 12), resumed with 2 threads.
    size=$(head -n 38 "$tmp/full/trials.csv" | wc -c)
    cp -r "$tmp/full" "$tmp/trunc" && truncate -s $((size + 25)) "$tmp/trunc/trials.csv"
    mc --jobs 2 --out "$tmp/trunc" --resume > "$tmp/resume2.log" || fail "second --resume failed"
    grep -q "12 of 16 trials done" "$tmp/resume2.log" || fail "did not resume at 12: $(cat "$tmp/resume2.log")"
    cmp "$tmp/full/trials.csv" "$tmp/trunc/trials.csv" || fail "truncated-and-resumed differs"
    # Nothing left to do: the same file.
    mc --out "$tmp/trunc" --resume >/dev/null || fail "resume of a complete study failed"
    cmp "$tmp/full/trials.csv" "$tmp/trunc/trials.csv" || fail "resume of a complete study changed it"
    # Another study file is refused, nothing changed.
    printf 'extends = "%s"\n[study]\nseed = 1\n' "$PWD/$study" > "$tmp/other.toml"
    cp "$tmp/full/trials.csv" "$tmp/before.csv"
    err=$("$pkmlab" montecarlo --config "$tmp/other.toml" --trials 16 --no-robust-design \
          --no-figures --out "$tmp/full" --resume 2>&1 >/dev/null) && fail "resume into another study accepted"
    grep -q "study.json differs" <<<"$err" || fail "unclear message: $err"
    cmp "$tmp/full/trials.csv" "$tmp/before.csv" || fail "a refused resume changed trials.csv"
    echo "ok [$case_name]: resumed runs give the uninterrupted run's bytes"
    ;;
  failures)
    # Huge initial position errors and absurd leg masses: unreachable, singular and non-physical
    # machines. They are rows with their reason, counted in the summary, never in a statistic.
    printf 'extends = "%s"\n' "$PWD/$study" > "$tmp/bad.toml"
    cat >> "$tmp/bad.toml" <<'TOML'
[vary.initial_position]
sigma_mm = 150.0
[vary.leg_inertia]
distribution = "normal"
sigma_percent = 150.0
TOML
    "$pkmlab" montecarlo --config "$tmp/bad.toml" --trials 16 --no-robust-design --jobs 2 \
      --out "$tmp/bad" >/dev/null || fail "a study with failing trials must still succeed"
    rows=$(($(wc -l < "$tmp/bad/trials.csv") - 1))
    [ "$rows" -eq 48 ] || fail "failed trials were dropped: $rows rows"
    failed=$(grep -c ',failed,' "$tmp/bad/trials.csv")
    [ "$failed" -gt 0 ] || fail "no failed trial"
    grep -qE ',failed,(unreachable|singular),' "$tmp/bad/trials.csv" || fail "no unreachable/singular trial"
    grep -q ',failed,invalid_parameters,machine,' "$tmp/bad/trials.csv" || fail "no invalid_parameters trial"
    python3 - "$tmp/bad/summary.json" "$failed" <<'PY' || fail "summary does not count the failures"
import json, sys
s = json.load(open(sys.argv[1]))
failed = sum(c["failed"] for c in s["controllers"])
by_reason = sum(sum(c["failures_by_reason"].values()) for c in s["controllers"])
assert failed == int(sys.argv[2]) == by_reason, (failed, by_reason, sys.argv[2])
for c in s["controllers"]:
    assert c["ok"] + c["failed"] == 16
    assert c["metrics"]["e_max_mm"]["n"] == c["ok"]
PY
    grep -q "unreachable\|singular" "$tmp/bad/summary.md" || fail "summary.md lacks the reasons"
    [ -f "$tmp/bad/emax_distribution.png" ] || fail "no figure"
    echo "ok [$case_name]: $failed failed rows, counted by reason"
    ;;
  robust)
    # A tiny robust design: it runs, is reported, and is the same for any --jobs.
    sed '/^max_evaluations = /s/= .*/= 3/; /^trials = 32/s/= .*/= 3/' "$study" > "$tmp/rd.toml"
    for j in 1 2; do
      "$pkmlab" montecarlo --config "$tmp/rd.toml" --trials 4 --no-figures --jobs $j \
        --out "$tmp/rd$j" > "$tmp/rd$j.log" || fail "robust design failed: $(cat "$tmp/rd$j.log")"
    done
    cmp "$tmp/rd1/robust_design.json" "$tmp/rd2/robust_design.json" || fail "robust design depends on --jobs"
    grep -q "Robust design of PBRC" "$tmp/rd1/summary.md" || fail "summary.md lacks the robust design"
    python3 - "$tmp/rd1/robust_design.json" <<'PY' || fail "robust_design.json incomplete"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["evaluations"] <= 3 and len(j["history"]) == j["evaluations"]
assert set(j["best"]) == {"K", "Lambda"}
assert j["validation"]["trials"] == 4
PY
    echo "ok [$case_name]"
    ;;
  *) fail "unknown case" ;;
esac
exit 0
