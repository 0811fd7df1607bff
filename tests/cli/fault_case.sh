#!/usr/bin/env bash
# One fault-handling test case (issue 10, items 1-13): fault_case.sh PKMLAB CASE, run from the
# source tree (the shipped configurations are read by relative path). Bad input and faults must
# destroy nothing, allocate nothing unbounded, leave nothing half-written, and every refusal must
# say what and why. Exit 0 = pass, 77 = skipped (no way to provoke the fault here), else fail.
# The helpers are fault_lib.sh's; round two's cases (issue 23) are fault2_case.sh's.
pkmlab=$1
case_name=$2
# shellcheck source=tests/cli/fault_lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"

case "$case_name" in
  output_is_input)
    # Item 1: an output that is one of the run's inputs, by name, hard link or symbolic link, is
    # refused and the input stays byte-identical; report never writes inside a results subfolder.
    cp experiments/configs/paper.toml "$tmp/s.toml"
    sum=$(sha256sum < "$tmp/s.toml")
    ln "$tmp/s.toml" "$tmp/hard.toml"
    ln -s "$tmp/s.toml" "$tmp/soft.toml"
    for o in s.toml hard.toml soft.toml; do
      expect_error "refusing to write" "$o" "input of this run" -- \
        kinematics --trajectory --config "$tmp/s.toml" --out "$tmp/$o"
      expect_error "refusing to write" "$o" "input of this run" -- \
        inverse-dynamics --config "$tmp/s.toml" --out "$tmp/$o"
      [ "$(sha256sum < "$tmp/s.toml")" = "$sum" ] || fail "the configuration changed (--out $o)"
    done
    [ "$(cd "$tmp" && ls -A | sort | tr '\n' ' ')" = "hard.toml s.toml soft.toml " ] \
      || fail "files left beside the configuration: $(ls -A "$tmp")"
    mkdir -p "$tmp/R/table2"
    printf '{"kept": true}\n' > "$tmp/R/table2/table2.json"
    rsum=$(sha256sum < "$tmp/R/table2/table2.json")
    expect_error "report --out" "inside" -- \
      report --results "$tmp/R" --out "$tmp/R/table2/table2.json"
    expect_error "report --out" "inside" -- report --results "$tmp/R" --out "$tmp/R/table2/REPORT.md"
    [ "$(sha256sum < "$tmp/R/table2/table2.json")" = "$rsum" ] || fail "a result file was overwritten"
    [ "$(find "$tmp/R" -type f | wc -l)" -eq 1 ] || fail "report wrote in the results: $(find "$tmp/R" -type f)"
    ;;
  size_limits)
    # Item 2: sizes, rates and durations beyond the stated limits are refused before anything is
    # allocated or written, naming the option or field and the limit.
    expect_error "--rate" "exceed the limit" -- \
      kinematics --trajectory --rate 1e12 --out "$tmp/out/k.csv"
    expect_error "--rate" "exceed the limit" -- inverse-dynamics --rate 1e12 --out "$tmp/out/f.csv"
    printf '[simulation]\nt_end = 1e9\n' | write t.toml
    expect_error "simulation.t_end" "at most" -- simulate --config "$tmp/t.toml" --out "$tmp/out/s"
    printf '[simulation]\noutput_rate_hz = 1e12\n' | write r.toml
    expect_error "simulation.output_rate_hz" "at most" -- \
      simulate --config "$tmp/r.toml" --out "$tmp/out/s"
    printf '[simulation]\ncontrol = "sampled"\ncontrol_rate_hz = 1e9\n' | write c.toml
    expect_error "simulation.control_rate_hz" "at most" -- \
      simulate --config "$tmp/c.toml" --out "$tmp/out/s"
    # Within the rate limit, but too many control updates over the run.
    printf '[simulation]\ncontrol = "sampled"\ncontrol_rate_hz = 1e5\nt_end = 1000\noutput_rate_hz = 1\n' \
      | write u.toml
    expect_error "simulation.control_rate_hz" "control updates" "exceed the limit" -- \
      simulate --config "$tmp/u.toml" --out "$tmp/out/s"
    expect_error "--trials 99999999999999" "not an integer in [1, " -- \
      montecarlo --trials 99999999999999 --jobs 1 --no-figures --out "$tmp/out/mc"
    no_leftovers "$tmp"
    ;;
  output_lock)
    # Item 3: one writer per output set. (a) The lock held by another process: a second run is
    # refused and the first run's set is intact. (b) The outputs appear by rename, run.json last.
    # (c) The issue's probe, two real runs: the second is refused naming the first; SIGTERM on the
    # first removes its lock and temporaries and publishes no manifest.
    mc=(montecarlo --trials 4 --jobs 1 --no-robust-design --no-figures)
    D="$tmp/D"
    run "${mc[@]}" --seed 1 --out "$D" >/dev/null || fail "the first run failed"
    before=$(cd "$D" && sha256sum ./*)
    err=$( (flock -n 9 || { echo "cannot take the lock with flock(1)"; exit; }
            run "${mc[@]}" --seed 2 --out "$D" 2>&1 >/dev/null; echo "rc=$?") \
           9> "$D/.pkmlab-montecarlo.lock")
    grep -q '^rc=[1-9]' <<<"$err" || fail "a second writer was not refused: $err"
    grep -qF "'$D' is being written by another pkmlab run" <<<"$err" || fail "unclear message: $err"
    [ "$(cd "$D" && sha256sum ./*)" = "$before" ] || fail "the first run's files changed"
    rm -f "$D/.pkmlab-montecarlo.lock"
    echo "ok [$case_name]: lock held: ${err%$'\n'rc=*}"
    if strace -f -qq -o "$tmp/trace" -e trace=rename,renameat,renameat2 true 2>/dev/null; then
      # LeakSanitizer cannot run under ptrace: off for this one traced run (sanitize preset).
      ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
        strace -f -qq -o "$tmp/trace" -e trace=rename,renameat,renameat2 \
        timeout "$limit" "$pkmlab" "${mc[@]}" --seed 1 --out "$tmp/D2" >/dev/null \
        || fail "the traced run failed"
      # The set's own bookkeeping (.pkmlab-NAME.commit, its journal, and .pkmlab-NAME.files) is
      # not a result.
      renamed=$(sed -nE '/= 0$/ s/.*"([^"]*)".*/\1/p' "$tmp/trace" | sed 's#.*/##' | grep -v '^\.pkmlab-')
      [ "$(tail -n 1 <<<"$renamed")" = "run.json" ] || fail "run.json is not renamed last: $renamed"
      for f in trials.csv summary.json summary.md; do
        grep -qx "$f" <<<"$renamed" || fail "$f not written by rename: $renamed"
      done
      echo "ok [$case_name]: renames in order: $(tr '\n' ' ' <<<"$renamed")"
    else
      echo "note [$case_name]: strace unusable here; the rename order is not checked"
    fi
    E="$tmp/E"
    # A long run (about an hour): ended by SIGTERM below, by a CPU-time limit if this script dies.
    (ulimit -t 120; exec "$pkmlab" montecarlo --trials 100000 --seed 1 --jobs 1 --no-robust-design \
      --no-figures --out "$E" >/dev/null 2>&1) &
    first=$!
    for _ in $(seq 600); do [ -s "$E/trials.csv" ] && break; sleep 0.1; done
    [ -s "$E/trials.csv" ] || { kill -TERM $first; fail "the first run did not start"; }
    err=$(run "${mc[@]}" --seed 2 --out "$E" 2>&1 >/dev/null); rc=$?
    kill -TERM $first; wait $first; brc=$?
    [ $rc -ne 0 ] || fail "the second writer exited 0"
    grep -qF "'$E' is being written by another pkmlab run (pid $first" <<<"$err" \
      || fail "message lacks the directory or the first run's pid: $err"
    [ $brc -eq 143 ] || fail "the first run ended with $brc after SIGTERM, not by the signal"
    no_leftovers "$E"
    [ ! -e "$E/run.json" ] && [ ! -e "$E/summary.json" ] || fail "an unfinished run published a set"
    echo "ok [$case_name]: $err"
    ;;
  key_as_path)
    # Item 4: a key that becomes a file name may not leave the output directory.
    mkdir -p "$tmp/out"
    for key in '../../evil' '.hidden'; do
      printf '[table2]\nrows = ["%s"]\nuncertainty_factors = [0.8]\n[controllers."%s"]\ntype = "idc"\n' \
        "$key" "$key" | write k.toml
      expect_error "k.toml:2:" "table2.rows" "'$key' names a file" -- \
        table2 --config "$tmp/k.toml" --out "$tmp/out/x/sub"
    done
    # The adaptive study's controller key names a section and its figures' files.
    printf '[adaptive]\ncontroller = "../../evil"\n' | write k.toml
    expect_error "k.toml:2:" "adaptive.controller" "names a file" -- \
      adaptive --config "$tmp/k.toml" --results "$tmp/out/x/sub"
    printf '[adaptive]\ncontroller = "nosuch"\n' | write k.toml
    expect_error "k.toml:2:" "adaptive.controller" "names no section [controllers.nosuch]" -- \
      adaptive --config "$tmp/k.toml" --results "$tmp/out/x/sub"
    [ -z "$(find "$tmp" -type f ! -name k.toml)" ] || fail "written: $(find "$tmp" -type f ! -name k.toml)"
    ;;
  crosscheck_heavy_mass)
    # Item 5: a mass the models are not meant for is refused at once with the range (no Simbody
    # integration that runs for minutes); so is an extreme ratio of masses.
    printf '[masses]\nm_p = 1e12\n' | write m.toml
    expect_error "m.toml:2:" "masses.m_p" "1e+12" "(0, 1000] kg" -- \
      crosscheck --config "$tmp/m.toml" --duration 0.5 --out "$tmp/out/cc"
    printf '[masses]\nm_p = 1000\nm_s = 0.01\nm_l = 0.01\n' | write r.toml
    expect_error "masses.m_p" "lightest body" -- \
      crosscheck --config "$tmp/r.toml" --duration 0.5 --out "$tmp/out/cc"
    ;;
  gains_infeasible)
    # Item 6: no feasible point: exit 5, the JSON's verdict, the convergence figure still drawn.
    sed -e 's/^force_limit_N = 60.0 /force_limit_N = 0.001 /' \
        -e '/^\[optimise_gains.idc\]/,/^\[/{s/max_evaluations = 60 }/max_evaluations = 6 }/;s/max_evaluations = 40,/max_evaluations = 4,/}' \
        experiments/configs/optimise_gains.toml | write og.toml
    grep -q '^force_limit_N = 0.001 ' "$tmp/og.toml" && grep -q 'max_evaluations = 6 }' "$tmp/og.toml" \
      || fail "the configuration edit did not apply"
    err=$(run optimise-gains --controller idc --config "$tmp/og.toml" --results "$tmp/r" 2>&1 >/dev/null)
    rc=$?
    [ $rc -eq 5 ] || fail "exit code $rc, expected 5 (no feasible point): $err"
    grep -q "no feasible point" <<<"$err" || fail "message lacks 'no feasible point': $err"
    j="$tmp/r/optimisation/gains_idc.json"
    grep -q '"verdict": "no feasible point' "$j" || fail "gains_idc.json has no verdict"
    grep -q '"feasible": true' "$j" && fail "gains_idc.json calls a point feasible"
    # Independently: every evaluation's peak force exceeds the 0.001 N limit (history.csv).
    h="$tmp/r/optimisation/gains_idc/history.csv"
    awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next }
             { ++n; if ($c["peak_force_N"] <= 0.001 || $c["feasible"] != 0) bad = 1 }
             END { exit (n >= 1 && n <= 10 && !bad) ? 0 : 1 }' "$h" \
      || fail "history.csv: not 1 to 10 evaluations all above the force limit"
    for ext in png pdf; do
      [ -s "$tmp/r/figures/convergence_gains_idc.$ext" ] || fail "no convergence_gains_idc.$ext"
    done
    [ "$(head -c 4 "$tmp/r/figures/convergence_gains_idc.pdf")" = "%PDF" ] || fail "not a PDF"
    no_leftovers "$tmp/r"
    echo "ok [$case_name]: $err"
    ;;
  disk_full)
    # Item 7: a full disk (a small tmpfs; else a file-size limit, EFBIG): the message names the
    # path and the system's reason, and no partial set and no temporary is left.
    cfg=experiments/configs/simulate_pbrc.toml
    run simulate --config "$cfg" --out "$tmp/ref" >/dev/null || fail "the reference run failed"
    ts=$(stat -c %s "$tmp/ref/timeseries.csv")
    T="$tmp/full"
    mkdir -p "$T"
    # FAULT_CASE_NO_TMPFS=1 tries the file-size limit only (to exercise that path where mount works).
    if [ -z "${FAULT_CASE_NO_TMPFS:-}" ] && mount -t tmpfs -o size=64k tmpfs "$T" 2>/dev/null; then
      mounted=$T
      expect_error "cannot write '$T/f.csv'" "No space left on device" -- inverse-dynamics --out "$T/f.csv"
      [ -z "$(find "$T" -type f)" ] || fail "left on the full disk: $(find "$T" -type f)"
      umount "$T"; mounted=""
      # Sizes around the time series: it fits, then metrics.json or run.json does not.
      page=$(getconf PAGESIZE 2>/dev/null || echo 4096)
      pages=$(((ts + page - 1) / page))
      late=0 ok=0
      for p in $(seq $((pages - 1)) $((pages + 5))); do
        mount -t tmpfs -o size=$((p * page)) tmpfs "$T" || fail "mount failed"
        mounted=$T
        err=$(run simulate --config "$cfg" --out "$T/sim" 2>&1 >/dev/null); rc=$?
        if [ $rc -eq 0 ]; then
          for f in timeseries.csv metrics.json; do
            cmp -s "$T/sim/$f" "$tmp/ref/$f" || fail "$p pages: $f differs from the reference run"
          done
          [ -s "$T/sim/run.json" ] || fail "$p pages: no run.json"
          ok=$((ok + 1))
        else
          grep -qE "cannot write '$T/sim/(timeseries.csv|metrics.json|run.json|.pkmlab-simulate.commit)'.*: No space left on device" \
            <<<"$err" || fail "$p pages: message lacks the path or the reason: $err"
          grep -qE "(metrics|run)\.json'" <<<"$err" && late=$((late + 1))
          [ -z "$(find "$T" -type f)" ] || fail "$p pages: partial set left: $(find "$T" -type f) ($err)"
          echo "ok [$case_name]: $p pages: $err"
        fi
        umount "$T"; mounted=""
      done
      [ $late -ge 1 ] || fail "no size made a file after the time series fail"
      [ $ok -ge 1 ] || fail "no size let the run succeed"
    elif (ulimit -f 1 2>/dev/null); then
      echo "note [$case_name]: cannot mount a tmpfs; provoking EFBIG with ulimit -f instead"
      err=$( (trap '' XFSZ; ulimit -f $((ts / 2048)); \
              "$pkmlab" simulate --config "$cfg" --out "$T/sim" 2>&1 >/dev/null; echo "rc=$?") )
      grep -q '^rc=[1-9]' <<<"$err" || fail "exit code 0 above the file-size limit: $err"
      grep -qF "cannot write '$T/sim/timeseries.csv'" <<<"$err" || fail "message lacks the path: $err"
      grep -qF "File too large" <<<"$err" || fail "message lacks the system's reason: $err"
      [ -z "$(find "$T" -type f)" ] || fail "partial set left: $(find "$T" -type f)"
      echo "ok [$case_name]: ${err%$'\n'rc=*}"
    else
      echo "skip [$case_name]: neither a tmpfs nor a file-size limit is available"
      exit 77
    fi
    ;;
  out_of_range_numbers)
    # Item 8: what does not fit the type, and physical quantities out of their stated range.
    expect_error "--seed 99999999999999999999999" "[0, $(((1 << 63) - 1))]" -- \
      montecarlo --seed 99999999999999999999999 --trials 2 --jobs 1 --no-robust-design --no-figures \
      --out "$tmp/out/mc"
    printf '[masses]\nm_p = 1e300\n' | write m.toml
    expect_error "masses.m_p" "1e+300" "must lie in" -- simulate --config "$tmp/m.toml" --out "$tmp/out/s"
    printf '[simulation]\nt_end = 1e-9\n' | write t.toml
    expect_error "simulation.t_end" "1e-09" "at least 2" -- simulate --config "$tmp/t.toml" --out "$tmp/out/s"
    printf '[machine]\ng = 1e300\n' | write g.toml
    expect_error "machine.g" "1e+300" "must lie in" -- simulate --config "$tmp/g.toml" --out "$tmp/out/s"
    expect_error "machine.g" "1e+300" -- inverse-dynamics --config "$tmp/g.toml" --out "$tmp/out/f.csv"
    ;;
  stroke_limit)
    # Item 9: IK refuses a point whose slider lies outside its stroke, naming the joint and by how
    # much. Independently, IK of the 3-PRC (MODEL.md section 1): u = P_i (p + (b - a) r_i),
    # d_i = u.d0_i + sqrt((u.d0_i)^2 - |u|^2 + l^2); leg 1 has r = z, s0 = x, d0 = (0, -sin a, cos a).
    # The stroke d in [-f d_max, (1 - f) d_max], f = machine.stroke_home_fraction (0.5 default).
    for f in 0.5 0.1; do
      : | write f.toml  # the default machine: f = 0.5
      [ "$f" = 0.5 ] || printf '[machine]\nstroke_home_fraction = %s\n' "$f" | write f.toml
      read -r d1 lo hi by < <(awk -v f="$f" 'BEGIN { a = 0.336; b = 0.152; l = 0.4; dmax = 0.310;
        al = atan2(1, 1) * 4 / 6; uy = 0; uz = 0.3 + (b - a); ud = -sin(al) * uy + cos(al) * uz;
        d = ud + sqrt(ud * ud - (uy * uy + uz * uz) + l * l);
        printf "%.15g %.15g %.15g %.15g\n", d, -f * dmax, (1 - f) * dmax, d - (1 - f) * dmax }')
      expect_error "joint d1 = " "outside its range" -- kinematics --config "$tmp/f.toml" --point 0 0 0.3
      read -r got_d1 got_lo got_hi got_by < <(sed -nE \
        's/.*joint d1 = ([-0-9.e+]+) m lies outside its range \[([-0-9.e+]+), ([-0-9.e+]+)\] m by ([-0-9.e+]+) m.*/\1 \2 \3 \4/p' <<<"$err")
      [ -n "${got_by:-}" ] || fail "cannot read the joint, range and excess from: $err"
      awk -v a="$got_d1 $got_lo $got_hi $got_by" -v b="$d1 $lo $hi $by" 'BEGIN {
        split(a, x, " "); split(b, y, " ");
        for (i = 1; i <= 4; ++i) if (x[i] - y[i] > 1e-9 || y[i] - x[i] > 1e-9) exit 1 }' \
        || fail "f = $f: expected d1 = $d1 in [$lo, $hi], by $by; got: $err"
    done
    # The paper's path (d in [-0.014, 0.065] m) stays inside the default stroke.
    run kinematics --trajectory --rate 100 --out "$tmp/traj/k.csv" >/dev/null || fail "trajectory refused"
    awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i ~ /^d[123]$|^q[123]$/) c[++n] = i; next }
             { for (k = 1; k <= n; ++k) if ($c[k] < -0.155 || $c[k] > 0.155) exit 1; ++rows }
             END { exit (n == 3 && rows > 100) ? 0 : 2 }' "$tmp/traj/k.csv" \
      || fail "the trajectory's joints: $(head -n 1 "$tmp/traj/k.csv")"
    ;;
  null_statistics)
    # Item 10: every trial fails: no sample, so every statistic is null in summary.json and "-" in
    # summary.md (never 0.0).
    printf 'extends = "%s"\n[vary.initial_position]\nsigma_mm = 1000\n' \
      "$PWD/experiments/configs/montecarlo_default.toml" | write mc.toml
    "$pkmlab" config --config "$tmp/mc.toml" | grep -q '^sigma_mm = 1000' \
      || fail "the configuration edit did not apply"
    m="$tmp/mc"
    run montecarlo --config "$tmp/mc.toml" --trials 3 --jobs 1 --no-robust-design --no-figures \
      --out "$m" >/dev/null || fail "the study failed"
    # Independently from trials.csv: every trial of every controller failed.
    awk -F, 'NR > 1 { ++n; if ($3 != "failed") bad = 1 } END { exit (n == 9 && !bad) ? 0 : 1 }' \
      "$m/trials.csv" || fail "not 9 failed trials in trials.csv"
    stats=$(grep -E '^ *"(mean|std|min|max|p5|p50|p95)": ' "$m/summary.json")
    [ "$(wc -l <<<"$stats")" -ge 21 ] || fail "summary.json has too few statistics: $stats"
    bad=$(grep -v ': null,\?$' <<<"$stats") && fail "statistics over no sample: $bad"
    ns=$(grep -E '^ *"n": ' "$m/summary.json")
    bad=$(grep -v '"n": 0,\?$' <<<"$ns") && fail "n is not 0: $bad"
    rows=$(awk '/^\| controller \| metric \|/ { t = 1; next } t && /^\|---/ { next }
                t && /^\|/ { print; next } t { exit }' "$m/summary.md")
    [ -n "$rows" ] || fail "summary.md has no statistics table"
    bad=$(awk -F'|' '{ for (i = 4; i < NF; ++i) { gsub(/ /, "", $i); if ($i != "-") { print; break } } }' \
      <<<"$rows")
    [ -z "$bad" ] || fail "summary.md gives numbers over no sample: $bad"
    echo "ok [$case_name]: $(wc -l <<<"$stats") null statistics, $(wc -l <<<"$rows") rows of '-'"
    ;;
  report_no_results)
    # Item 11: a results folder that is missing or holds none of the files a report reads.
    expect_error "report --results $tmp/nonexistent" "not a directory" -- \
      report --results "$tmp/nonexistent" --out "$tmp/out/REPORT.md"
    if [ ! -e /nonexistent ]; then
      expect_error "report --results /nonexistent" "not a directory" -- \
        report --results /nonexistent --out "$tmp/out/REPORT.md"
    fi
    mkdir -p "$tmp/empty"
    expect_error "report --results $tmp/empty" "none of the result files" "section 'Table 2' skipped" -- \
      report --results "$tmp/empty" --out "$tmp/out/REPORT.md"
    [ -z "$(ls -A "$tmp/empty")" ] || fail "report wrote into the empty results folder"
    # With one study's results the report is written, and the other sections are warned about.
    printf '[table2]\nrows = ["idc"]\nuncertainty_factors = [0.8]\n[controllers.idc]\ntype = "idc"\n' \
      | write t2.toml
    run table2 --config "$tmp/t2.toml" --out "$tmp/res/prc3/table2" >/dev/null || fail "table2 failed"
    err=$(run report --results "$tmp/res" --out "$tmp/res/REPORT.md" 2>&1 >/dev/null) \
      || fail "report over table2's results failed: $err"
    grep -qF "section 'Monte Carlo' skipped" <<<"$err" || fail "no warning for a skipped section: $err"
    grep -q "Table 2" "$tmp/res/REPORT.md" || fail "REPORT.md lacks the Table 2 section"
    ;;
  reproducible_pdf)
    # Item 12: the same figures, byte for byte, from two runs at different times (the Monte-Carlo
    # study's figures, the machine's drawing); the PDF's /CreationDate is SOURCE_DATE_EPOCH's (else
    # the epoch's) and its xref offsets stay valid.
    n=0
    twice() {  # twice NAME ARGS...: pkmlab ARGS --out $tmp/NAME1, then NAME2; cmp their figures
      local name=$1 k f
      shift
      for k in 1 2; do
        env -u SOURCE_DATE_EPOCH timeout "$limit" "$pkmlab" "$@" --out "$tmp/$name$k" >/dev/null \
          || fail "$* failed"
        [ $k -eq 2 ] || sleep 1.1  # a second apart: a wall-clock date would differ
      done
      for f in "$tmp/${name}1"/*.pdf "$tmp/${name}1"/*.png; do
        [ -s "$f" ] || continue
        cmp "$f" "$tmp/${name}2/${f##*/}" || fail "$name: ${f##*/} differs between two runs"
        n=$((n + 1))
      done
    }
    twice mc montecarlo --trials 4 --jobs 1 --no-robust-design
    twice d draw
    [ $n -ge 6 ] || fail "expected 3 figures as PNG and PDF, compared $n files"
    for f in "$tmp"/mc1/*.pdf "$tmp"/d1/*.pdf; do
      stamp=$(grep -ao '/CreationDate (D:[0-9]*' "$f" | grep -o '[0-9]*$')
      [ "$stamp" = "$(date -u -d @0 +%Y%m%d%H%M%S)" ] || fail "${f##*/}: /CreationDate $stamp"
      pdf_xref_valid "$f"
    done
    SOURCE_DATE_EPOCH=86400 timeout "$limit" "$pkmlab" draw --out "$tmp/d3" >/dev/null || fail "draw failed"
    for f in "$tmp"/d3/*.pdf; do
      stamp=$(grep -ao '/CreationDate (D:[0-9]*' "$f" | grep -o '[0-9]*$')
      [ "$stamp" = "$(date -u -d @86400 +%Y%m%d%H%M%S)" ] || fail "${f##*/}: SOURCE_DATE_EPOCH not used: $stamp"
      pdf_xref_valid "$f"
    done
    echo "ok [$case_name]: $n figure files identical; /CreationDate fixed; xref valid"
    ;;
  unknown_command)
    # Item 13: an unknown subcommand is named, the valid ones listed, exit 64 (EX_USAGE).
    err=$(run frobnicate 2>&1 >/dev/null); rc=$?
    [ $rc -eq 64 ] || fail "exit code $rc, expected 64: $err"
    grep -qF "'frobnicate'" <<<"$err" || fail "message does not name 'frobnicate': $err"
    subs=$(run --help | awk '/^Subcommands:/ { s = 1; next } s && NF { print $1 }')
    [ "$(wc -l <<<"$subs")" -ge 10 ] || fail "cannot read the subcommands from --help: $subs"
    for s in $subs; do
      grep -qE "(: | )$s(,|  *\(|$)" <<<"$err" || fail "message does not list '$s': $err"
    done
    echo "ok [$case_name]: $err"
    ;;
  mc_rerun_interrupted)
    # Not registered (fails at the time of writing; see the report to the lead): a complete set,
    # then a fresh run into the same directory interrupted by SIGTERM. The earlier run's run.json
    # must not remain beside the new run's partial trials.csv (a manifest of another run).
    D="$tmp/D"
    run montecarlo --trials 4 --seed 1 --jobs 1 --no-robust-design --no-figures --out "$D" >/dev/null \
      || fail "the first run failed"
    (ulimit -t 120; exec "$pkmlab" montecarlo --trials 100000 --seed 1 --jobs 1 --no-robust-design \
      --no-figures --out "$D" >/dev/null 2>&1) &
    second=$!
    for _ in $(seq 600); do [ -e "$D/.pkmlab-montecarlo.lock" ] && [ ! -e "$D/summary.json" ] && break; sleep 0.1; done
    sleep 1
    kill -TERM $second; wait $second
    no_leftovers "$D"
    if [ -e "$D/run.json" ]; then
      rows=$(($(wc -l < "$D/trials.csv") - 1))
      fail "run.json of the earlier run (trials 4) left beside a trials.csv of $rows rows of the interrupted run"
    fi
    ;;
  *) fail "unknown case" ;;
esac
exit 0
