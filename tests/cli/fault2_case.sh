#!/usr/bin/env bash
# One fault-handling test case of round two (issue 23; round one is fault_case.sh):
# fault2_case.sh PKMLAB CASE, run from the source tree. Exit 0 = pass, 77 = skipped, else fail.
pkmlab=$1
case_name=$2
# shellcheck source=tests/cli/fault_lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"

# A Table 2 of the given rows and factors (TOML arrays' insides), 0.3 s long: a few ms a loop.
# rows is line 5, uncertainty_factors line 6.
table2_cfg() {
  cat <<EOF
[simulation]
t_end = 0.3
[metrics]
[table2]
rows = [$1]
uncertainty_factors = [$2]
[controllers.idc]
type = "idc"
label = "IDC"
omega_n_hz = 3.0
zeta = 1.0
EOF
  case "$1" in *pbrc*) printf '[controllers.pbrc]\ntype = "pbrc"\nK = 150.0\nLambda = 200.0\nd = 1.17\neps = 0.5\n' ;; esac
}
set_files() { (cd "$1" && find . -type f ! -name '.pkmlab-*' | sort | tr '\n' ' '); }

case "$case_name" in
  lock_not_followed)
    # Item 1: a lock path that is a link, a FIFO or a hard link of another file is refused and
    # that file is untouched; no run blocks on it.
    cp experiments/configs/simulate_pbrc.toml "$tmp/cfg.toml"
    sed -i 's/^t_end = .*/t_end = 0.2/' "$tmp/cfg.toml"
    sum=$(sha256sum < "$tmp/cfg.toml")
    mkdir -p "$tmp/o"
    lock="$tmp/o/.pkmlab-simulate.lock"
    for planted in "symbolic link:ln -s" "not a regular file:mkfifo" "hard links:ln"; do
      message=${planted%%:*} plant=${planted#*:}
      if [ "$plant" = mkfifo ]; then mkfifo "$lock"; else $plant "$tmp/cfg.toml" "$lock"; fi
      err=$(run simulate --config "$tmp/cfg.toml" --out "$tmp/o" 2>&1 >/dev/null); rc=$?
      [ $rc -ne 124 ] || fail "blocked on a lock planted by '$plant'"
      [ $rc -ne 0 ] || fail "a lock planted by '$plant' was accepted"
      grep -qF "$message" <<<"$err" || fail "unclear message ($plant): $err"
      [ "$(sha256sum < "$tmp/cfg.toml")" = "$sum" ] || fail "the configuration changed ($plant)"
      echo "ok [$case_name]: $err"
      rm "$lock"
    done
    run simulate --config "$tmp/cfg.toml" --out "$tmp/o" >/dev/null || fail "the clean run failed"
    no_leftovers "$tmp/o"
    ;;
  set_holds_this_run)
    # Items 3 and 4: a set holds exactly what its last run wrote; plot finds no earlier rows.
    table2_cfg '"idc", "pbrc"' '0.8' > "$tmp/a.toml"
    table2_cfg '"idc"' '0.8' > "$tmp/b.toml"
    R="$tmp/R"
    run table2 --config "$tmp/a.toml" --out "$R/table2" >/dev/null || fail "the first run failed"
    [ -e "$R/table2/metrics/pbrc_0.8.json" ] || fail "no pbrc row written: $(set_files "$R/table2")"
    run table2 --config "$tmp/b.toml" --out "$R/table2" >/dev/null || fail "the second run failed"
    left=$(cd "$R/table2" && find . -name '*pbrc*')
    [ -z "$left" ] || fail "the earlier run's files remain: $left"
    err=$(run plot --figure fig14 --results "$R" 2>&1 >/dev/null) \
      && fail "fig14 drawn from a set without PBRC"
    echo "ok [$case_name]: $(set_files "$R/table2") / plot: $err"
    no_leftovers "$R"
    ;;
  duplicate_entries)
    # Item 3: a list with a repeated entry is refused at validation, with file, line and key;
    # nothing of an earlier set changes.
    R="$tmp/R"
    table2_cfg '"idc"' '0.8' > "$tmp/ok.toml"
    run table2 --config "$tmp/ok.toml" --out "$R" >/dev/null || fail "the first run failed"
    before=$(cd "$R" && find . -type f -exec sha256sum {} + | sort)
    table2_cfg '"idc", "pbrc", "idc"' '0.8' > "$tmp/d.toml"
    expect_error "d.toml:5" "table2.rows[2]" '"idc"' "twice" -- table2 --config "$tmp/d.toml" --out "$R"
    table2_cfg '"idc"' '0.8, 0.8' > "$tmp/f.toml"
    expect_error "f.toml:6" "table2.uncertainty_factors" "twice" -- \
      table2 --config "$tmp/f.toml" --out "$R"
    sed 's/^factors = .*/factors = [0.8, 1.2, 0.8]/' experiments/configs/adaptive.toml > "$tmp/ad.toml"
    expect_error "ad.toml:" "factors" "twice" -- adaptive --config "$tmp/ad.toml" --results "$tmp/out"
    sed 's/^plants = .*/plants = ["rigid", "rigid"]/' experiments/configs/adaptive.toml > "$tmp/ap.toml"
    expect_error "ap.toml:" "plants" "twice" -- adaptive --config "$tmp/ap.toml" --results "$tmp/out"
    [ "$(cd "$R" && find . -type f -exec sha256sum {} + | sort)" = "$before" ] \
      || fail "the earlier set changed"
    ;;
  dead_temporaries)
    # Item 19: what a killed writer left is removed by the next run of the set; a live process's
    # temporaries are not.
    R="$tmp/R"
    table2_cfg '"idc"' '0.8' > "$tmp/a.toml"
    run table2 --config "$tmp/a.toml" --out "$R" >/dev/null || fail "the first run failed"
    sleep 0 & dead=$!
    wait $dead
    host=$(hostname | tr './' '__')
    touch "$R/metrics/idc_0.8.json.tmp.$dead" "$R/timeseries/idc_0.8.csv.tmp.$host.$dead.3"
    mkdir "$R/x.tmp.$host.$dead.0"
    touch "$R/metrics/alive.json.tmp.$$"
    run table2 --config "$tmp/a.toml" --out "$R" >/dev/null || fail "the second run failed"
    left=$(cd "$R" && find . -name '*.tmp*' | sort | tr '\n' ' ')
    [ "$left" = "./metrics/alive.json.tmp.$$ " ] || fail "temporaries after the run: $left"
    echo "ok [$case_name]: removed the dead writer's, kept $left"
    ;;
  input_files)
    # Item 11: every file read is a regular file of a stated size, checked before reading: no
    # hang on a FIFO, no unbounded read of /dev/zero, for configurations and for results.
    mkfifo "$tmp/f.toml"
    expect_error "f.toml" "not a regular file" -- simulate --config "$tmp/f.toml" --out "$tmp/out"
    expect_error "/dev/zero" "not a regular file" -- simulate --config /dev/zero --out "$tmp/out"
    { cat experiments/configs/paper.toml; head -c $((5 << 20)) /dev/zero | tr '\0' '#'; } > "$tmp/big.toml"
    expect_error "big.toml" "above the 4194304" -- kinematics --config "$tmp/big.toml" --point 0 0.3 0
    R="$tmp/R"
    table2_cfg '"idc"' '0.8' > "$tmp/a.toml"
    run table2 --config "$tmp/a.toml" --out "$R/table2" >/dev/null || fail "the table2 run failed"
    rm "$R/table2/timeseries/idc_0.8.csv"
    mkfifo "$R/table2/timeseries/idc_0.8.csv"
    err=$(run plot --figure fig9 --results "$R" 2>&1 >/dev/null); rc=$?
    [ $rc -ne 124 ] && [ $rc -ne 0 ] || fail "plot on a FIFO: rc $rc"
    grep -qF "not a regular file" <<<"$err" || fail "unclear message: $err"
    echo "ok [$case_name]: $err"
    rm "$R/table2/timeseries/idc_0.8.csv"
    rm "$R/table2/run.json"
    mkfifo "$R/table2/run.json"
    mkdir -p "$tmp/whole" && mv "$R" "$tmp/whole/prc3"  # the 3-PRC's folder of a results tree
    err=$(run report --results "$tmp/whole" --out "$tmp/REPORT.md" 2>&1 >/dev/null); rc=$?
    [ $rc -ne 124 ] && [ $rc -ne 0 ] && grep -qF "not a regular file" <<<"$err" \
      || fail "report on a FIFO: rc $rc: $err"
    echo "ok [$case_name]: $err"
    M="$tmp/M"
    run montecarlo --trials 2 --seed 1 --jobs 1 --no-robust-design --no-figures --out "$M" \
      >/dev/null || fail "the Monte-Carlo run failed"
    rm "$M/trials.csv"
    mkfifo "$M/trials.csv"
    err=$(run montecarlo --trials 2 --seed 1 --jobs 1 --no-robust-design --no-figures --out "$M" \
      --resume 2>&1 >/dev/null); rc=$?
    [ $rc -ne 124 ] && [ $rc -ne 0 ] && grep -qF "not a regular file" <<<"$err" \
      || fail "resume from a FIFO: rc $rc: $err"
    echo "ok [$case_name]: $err"
    ;;
  element_index)
    # Item 14: a bad array element is named by its index.
    { cat experiments/configs/simulate_pbrc.toml
      printf '[effects.force_pulse]\nforce_N = [0, nan, 0]\nstart_s = 0.1\nduration_s = 0.01\n'; } > "$tmp/p.toml"
    expect_error "p.toml:" "force_N[1]" "nan" "finite" -- simulate --config "$tmp/p.toml" --out "$tmp/out"
    sed 's/^compare_factors = .*/compare_factors = [0.8, inf]/' experiments/configs/optimise_w_control.toml > "$tmp/w.toml"
    expect_error "w.toml:" "compare_factors[1]" "finite" -- optimise-w-control --config "$tmp/w.toml" --results "$tmp/out"
    ;;
  printed_units)
    # Item 17: printed units are the machine's joints': N on the 3-PRC, N m on the Delta.
    out=$(run inverse-dynamics --config experiments/configs/delta.toml --out "$tmp/F.csv") \
      || fail "inverse-dynamics failed"
    grep -qE "prototype torques in \[.*\] N m$" <<<"$out" || fail "Delta: $out"
    out=$(run inverse-dynamics --config experiments/configs/paper.toml --out "$tmp/G.csv") \
      || fail "inverse-dynamics failed"
    grep -qE "prototype forces in \[.*\] N$" <<<"$out" || fail "3-PRC: $out"
    echo "ok [$case_name]: $out"
    ;;
  events_outside_run)
    # Item 6: a payload or force pulse outside [-lead, t_end) is refused, naming the key.
    sim=$(sed 's/^\[simulation\]$/[simulation]\nt_end = 0.5/' experiments/configs/simulate_pbrc.toml)
    printf '%s\n[effects.payload]\nmass_kg = 0.5\ntime_s = 900\n' "$sim" > "$tmp/p.toml"
    expect_error "p.toml:" "effects.payload.time_s" "outside the simulated interval" -- \
      simulate --config "$tmp/p.toml" --out "$tmp/out"
    printf '%s\n[effects.force_pulse]\nforce_N = [10, 0, 0]\nstart_s = 0.6\nduration_s = 0.01\n' \
      "$sim" > "$tmp/f.toml"
    expect_error "f.toml:" "effects.force_pulse.start_s" "never act" -- \
      simulate --config "$tmp/f.toml" --out "$tmp/out"
    printf '%s\n[effects.force_pulse]\nforce_N = [10, 0, 0]\nstart_s = -30\nduration_s = 1\n' \
      "$sim" > "$tmp/g.toml"
    expect_error "g.toml:" "effects.force_pulse.duration_s" "never act" -- \
      simulate --config "$tmp/g.toml" --out "$tmp/out"
    printf '%s\n[effects.payload]\nmass_kg = 0.5\ntime_s = 0.25\n' "$sim" > "$tmp/ok.toml"
    run simulate --config "$tmp/ok.toml" --out "$tmp/ok" >/dev/null || fail "a payload within the run was refused"
    ;;
  factor_range)
    # Item 7: one range for an uncertainty factor, from the command line or a file.
    expect_error "--factor" "1e-300" "[0.01, 100]" -- \
      simulate --config experiments/configs/simulate_pbrc.toml --factor 1e-300 --out "$tmp/out"
    sed 's/^factor = .*/factor = 0.001/' experiments/configs/simulate_pbrc.toml > "$tmp/u.toml"
    expect_error "u.toml:" "uncertainty.factor" "0.01" "100" -- simulate --config "$tmp/u.toml" --out "$tmp/out"
    table2_cfg '"idc"' '0.8, 1e-3' > "$tmp/t.toml"
    expect_error "t.toml:6" "uncertainty_factors[1]" "[0.01, 100]" -- table2 --config "$tmp/t.toml" --out "$tmp/out"
    ;;
  bench_empty)
    # Item 16: an empty benchmark selection is an error that says so, with or without --out.
    expect_error "no benchmark matches" "NONE" -- bench --benchmark_filter=NONE --out "$tmp/out"
    expect_error "no benchmark matches" "NONE" -- bench --benchmark_filter=NONE
    ;;
  replay_range)
    # Item 18: --replay names a trial of the study; --bench writes nothing, so not with --replay;
    # a replay's folder carries its run.json.
    mc=(montecarlo --trials 6 --seed 1 --jobs 1 --no-robust-design --no-figures)
    expect_error "--replay 6" "trials 0 to 5" -- "${mc[@]}" --replay 6 --out "$tmp/out"
    expect_error "--replay 9223372036854775807" -- "${mc[@]}" --replay 9223372036854775807 --out "$tmp/out"
    expect_error "--bench" "--replay" -- "${mc[@]}" --bench --replay 1 --out "$tmp/out"
    run "${mc[@]}" --replay 1 --out "$tmp/M" >/dev/null || fail "a replay failed"
    echo "ok [$case_name]: $(cd "$tmp/M" && find . -type f | sort | tr '\n' ' ')"
    [ -s "$tmp/M/replay/trial_1/run.json" ] || fail "no run.json in the replay's folder: $(ls -A "$tmp/M/replay/trial_1")"
    grep -q '"trial": 1' "$tmp/M/replay/trial_1/run.json" || fail "run.json does not name the trial"
    no_leftovers "$tmp/M"
    ;;
  machine_checked)
    # Item 5: a figure or a report section refuses data of another machine than its own.
    R="$tmp/R" D="$tmp/D"
    table2_cfg '"idc"' '0.8' > "$tmp/p.toml"
    { printf '[machine]\ntype = "delta"\n'; table2_cfg '"idc"' '0.8'; } > "$tmp/d.toml"
    run table2 --config "$tmp/p.toml" --out "$R/table2" >/dev/null || fail "3-PRC table2 failed"
    run table2 --config "$tmp/d.toml" --out "$D/table2" >/dev/null || fail "Delta table2 failed"
    expect_error "delta_idc" "prc3" -- plot --figure delta_idc --results "$R"
    expect_error "fig9" "delta" -- plot --figure fig9 --results "$D"
    run plot --figure fig9 --results "$R" >/dev/null || fail "fig9 on the 3-PRC's data failed"
    run plot --figure delta_idc --results "$D" >/dev/null || fail "delta_idc on the Delta's failed"
    # A results tree holds each machine's results in its folder (<results>/prc3/, .../delta/).
    mkdir -p "$tmp/W/prc3" "$tmp/X/delta" && cp -r "$D/table2" "$tmp/W/prc3/" \
      && cp -r "$R/table2" "$tmp/X/delta/"
    expect_error "holds results of the delta machine" -- report --results "$tmp/W" --out "$tmp/REPORT.md"
    expect_error "holds results of the prc3 machine" -- report --results "$tmp/X" --out "$tmp/REPORT.md"
    mkdir -p "$tmp/Y/prc3" && cp -r "$R/table2" "$tmp/Y/prc3/"
    run report --results "$tmp/Y" --out "$tmp/REPORT.md" >/dev/null 2>&1 \
      || fail "report on the 3-PRC's results in its folder failed"
    ;;
  resume_foreign_rows)
    # Item 8: --resume re-draws each kept row's parameters from (seed, k); a row of another seed
    # is refused, the study's own prefix resumes.
    mc=(montecarlo --jobs 1 --no-robust-design --no-figures)
    run "${mc[@]}" --trials 4 --seed 99 --out "$tmp/A" >/dev/null || fail "the seed-99 run failed"
    run "${mc[@]}" --trials 6 --seed 1 --stop-after-trials 2 --out "$tmp/B" >/dev/null 2>&1
    [ $? -eq 4 ] || fail "--stop-after-trials did not stop"
    cp "$tmp/B/trials.csv" "$tmp/own.csv"
    cp "$tmp/A/trials.csv" "$tmp/B/trials.csv"
    sum=$(sha256sum < "$tmp/B/trials.csv")
    err=$(run "${mc[@]}" --trials 6 --seed 1 --resume --out "$tmp/B" 2>&1 >/dev/null) \
      && fail "rows of seed 99 were resumed into a seed-1 study"
    grep -qF "trials.csv:2: trial 0" <<<"$err" && grep -qF "not this study's" <<<"$err" \
      || fail "unclear message: $err"
    [ "$(sha256sum < "$tmp/B/trials.csv")" = "$sum" ] || fail "the refused trials.csv changed"
    echo "ok [$case_name]: $err"
    cp "$tmp/own.csv" "$tmp/B/trials.csv"
    run "${mc[@]}" --trials 6 --seed 1 --resume --out "$tmp/B" >/dev/null || fail "own resume failed"
    run "${mc[@]}" --trials 6 --seed 1 --out "$tmp/C" >/dev/null || fail "the whole run failed"
    cmp -s "$tmp/B/trials.csv" "$tmp/C/trials.csv" || fail "resumed trials.csv differs from a whole run"
    ;;
  labels_escaped)
    # Item 9: a label with control characters is refused, naming the key; one with a comma,
    # a quote and a bar is quoted in CSV (RFC 4180) and escaped in markdown tables.
    { table2_cfg '"idc"' '0.8'; } | sed 's/^label = .*/label = "IDC x\\u0000y\\n"/' > "$tmp/c.toml"
    expect_error "c.toml:9" "controllers.idc.label" "control characters" -- \
      table2 --config "$tmp/c.toml" --out "$tmp/out"
    { table2_cfg '"idc"' '0.8'; } | sed 's/^label = .*/label = "IDC | ,\\"q"/' > "$tmp/l.toml"
    run table2 --config "$tmp/l.toml" --out "$tmp/T" >/dev/null || fail "a printable label was refused"
    python3 - "$tmp/T/table2.csv" <<'PY' || fail "table2.csv does not parse as RFC 4180"
import csv, sys
rows = list(csv.reader(open(sys.argv[1], newline="")))
assert len(rows) == 2 and len(rows[1]) == len(rows[0]), rows
assert rows[1][0] == 'IDC | ,"q', rows[1][0]
PY
    row=$(grep -F 'IDC' "$tmp/T/table2.md" | head -n 1)
    # Every unescaped bar of the row is a cell border: 9 of them for the 8 columns.
    bars=$(sed 's/\\|//g' <<<"$row" | tr -cd '|' | wc -c)
    [ "$bars" -eq 9 ] || fail "table2.md row split by the label ($bars bars): $row"
    echo "ok [$case_name]: $row"
    ;;
  failed_rows_marked)
    # Item 10: a failed run's row says so (status, failure) in every CSV of metrics, and no
    # metric of it is written as if valid.
    { table2_cfg '"idc", "blow"' '0.8' | sed 's/^\[simulation\]$/[simulation]\ncontrol = "sampled"/'
      printf '[controllers.blow]\ntype = "pd_gravity"\nkp = 1e8\nkd = 0\n'; } > "$tmp/b.toml"
    run table2 --config "$tmp/b.toml" --out "$tmp/T" >/dev/null 2>&1
    python3 - "$tmp/T/table2.csv" "$tmp/T/table2.json" <<'PY' || fail "the failed row is not marked"
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1], newline="")))
ok, bad = rows[0], rows[1]
assert ok["status"] == "ok" and ok["failure"] == "", ok
assert bad["status"] == "failed" and bad["failure"], bad
assert all(bad[k] == "" for k in ("t_s", "e_max_mm", "e_tol_mm")), bad
runs = json.load(open(sys.argv[2]))
runs = runs["runs"] if isinstance(runs, dict) else runs
failed = [r for r in runs if r["status"] != "ok"]
assert failed and all("peak_force_N" not in r for r in failed), failed
PY
    echo "ok [$case_name]: $(sed -n 3p "$tmp/T/table2.csv" | cut -c1-160)"
    ;;
  messages_name_the_field)
    # Items 12, 13 and 15: a refusal names the field and line the user wrote (and the other field
    # of a rule between two), a payload's refusal its own key, identify's settings before the run.
    printf '[masses]\nm_s = 1e-4\n' > "$tmp/m.toml"
    expect_error "m.toml:2:" "masses.m_s" "masses.m_p = 3.982 kg" "1e4 times" -- \
      kinematics --config "$tmp/m.toml" --point 0 0.3 0
    sim=$(cat experiments/configs/simulate_pbrc.toml)
    printf '%s\n[effects.payload]\nmass_kg = 1000\ntime_s = 1\n' "$sim" > "$tmp/p.toml"
    expect_error "p.toml:" "effects.payload.mass_kg" "1000" "masses.m_p" -- \
      simulate --config "$tmp/p.toml" --out "$tmp/out"
    sed 's/^q_quantum = .*/q_quantum = 1.0/' experiments/configs/identify.toml > "$tmp/q.toml"
    expect_error "q.toml:" "identification.q_quantum" "1000 counts" -- \
      identify --config "$tmp/q.toml" --results "$tmp/out"
    sed 's/^rate_hz = .*/rate_hz = 1/' experiments/configs/identify.toml > "$tmp/r.toml"
    expect_error "r.toml:" "identification.rate_hz" "samples" -- \
      identify --config "$tmp/r.toml" --results "$tmp/out"
    ;;
  links_in_sets)
    # Item 1, the rule on every writer: trials.csv (appended to on --resume) and bench's raw file
    # (written by Google Benchmark) are never written through a planted link.
    cp experiments/configs/paper.toml "$tmp/victim.toml"
    sum=$(sha256sum < "$tmp/victim.toml")
    mc=(montecarlo --jobs 1 --no-robust-design --no-figures --seed 1)
    run "${mc[@]}" --trials 4 --stop-after-trials 2 --out "$tmp/M" >/dev/null 2>&1
    # The link's target is a valid prefix (a user's copy elsewhere): it must not grow.
    mv "$tmp/M/trials.csv" "$tmp/elsewhere.csv"
    ln -s "$tmp/elsewhere.csv" "$tmp/M/trials.csv"
    csum=$(sha256sum < "$tmp/elsewhere.csv")
    err=$(run "${mc[@]}" --trials 4 --resume --out "$tmp/M" 2>&1 >/dev/null) \
      && fail "--resume appended through a link"
    grep -qF "is a symbolic link, which pkmlab never follows" <<<"$err" \
      || fail "unclear message: $err"
    [ "$(sha256sum < "$tmp/elsewhere.csv")" = "$csum" ] || fail "the link's target changed (resume)"
    echo "ok [$case_name]: $err"
    mkdir -p "$tmp/B"
    ln -s "$tmp/victim.toml" "$tmp/B/.bench.json.raw"
    run bench --benchmark_filter='BM_RightHandSide/0$' --benchmark_min_time=0.01 --out "$tmp/B" \
      >/dev/null 2>&1 || fail "bench --out failed"
    [ "$(sha256sum < "$tmp/victim.toml")" = "$sum" ] || fail "the link's target changed (bench)"
    [ -s "$tmp/B/bench.json" ] || fail "no bench.json"
    no_leftovers "$tmp/B"
    echo "ok [$case_name]: bench wrote $(cd "$tmp/B" && ls | tr '\n' ' ')"
    ;;
  composed_chain)
    # Issue 24: a composed configuration (extends): run.json records the merged document and the
    # whole chain; --resume refuses a study whose base changed, and resumes the unchanged chain.
    mkdir -p "$tmp/cfg/parts"
    printf 'schema = 1\n[simulation]\nt_end = 0.3\n' > "$tmp/cfg/parts/loop.toml"
    sed -n '/^\[controllers.idc\]/,/^zeta/p' experiments/configs/parts/controllers.toml \
      > "$tmp/cfg/parts/ctl.toml"
    printf '%s\n' 'schema = 1' 'extends = ["parts/loop.toml", "parts/ctl.toml"]' '[study]' \
      'name = "chain"' 'trials = 4' 'seed = 7' 'controllers = ["idc"]' > "$tmp/cfg/mc.toml"
    mc=(montecarlo --config "$tmp/cfg/mc.toml" --jobs 1 --no-figures)
    run "${mc[@]}" --out "$tmp/W" >/dev/null || fail "the composed study failed"
    run "${mc[@]}" --stop-after-trials 2 --out "$tmp/A" >/dev/null 2>&1
    [ $? -eq 4 ] || fail "--stop-after-trials did not stop"
    python3 - "$tmp/W/run.json" "$tmp/cfg" <<'PY' || fail "run.json does not record the chain"
import json, sys
c = json.load(open(sys.argv[1]))["config"]
paths = [f["path"] for f in c["files"]]
assert [p.split("/")[-1] for p in paths] == ["loop.toml", "ctl.toml", "mc.toml"], paths
assert "t_end = 0.3" in c["text"] and "extends" not in c["text"], c["text"]
assert c["files"][0]["text"] == open(sys.argv[2] + "/parts/loop.toml").read()
PY
    sed -i 's/^t_end = 0.3/t_end = 0.25/' "$tmp/cfg/parts/loop.toml"
    err=$(run "${mc[@]}" --resume --out "$tmp/A" 2>&1 >/dev/null) \
      && fail "resumed a study whose base configuration changed"
    grep -qi "resume" <<<"$err" || fail "unclear message: $err"
    refused=$err
    sed -i 's/^t_end = 0.25/t_end = 0.3/' "$tmp/cfg/parts/loop.toml"
    run "${mc[@]}" --resume --out "$tmp/A" >/dev/null || fail "the unchanged chain did not resume"
    # A base that is not a regular file is refused at the field that names it.
    rm "$tmp/cfg/parts/ctl.toml" && mkfifo "$tmp/cfg/parts/ctl.toml"
    expect_error "mc.toml:2" "extends[1]" -- "${mc[@]}" --out "$tmp/out"
    echo "ok [$case_name]: $refused; $err"
    ;;
  *) fail "unknown case" ;;
esac
exit 0
