# The helpers of the command-line cases (cli_case.sh, fault_case.sh, fault2_case.sh), sourced
# with pkmlab=$1 and case_name=$2 set: a temporary folder $tmp removed at exit, every run under `timeout` (a hang
# fails the case instead of blocking the suite), and the checks below.
set -u
tmp=$(mktemp -d)
mounted=""
cleanup() {
  [ -z "$mounted" ] || umount "$mounted" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 143' TERM INT  # so that the EXIT trap unmounts and cleans up on ctest's timeout
fail() { echo "FAIL [$case_name]: $*"; exit 1; }
limit=30  # seconds any single run may take before it counts as a hang

run() { timeout "$limit" "$pkmlab" "$@"; }

# expect_error MESSAGE_PART... -- ARGS: runs pkmlab ARGS, wants exit != 0 (and no timeout), every
# MESSAGE_PART in stderr, and nothing written under $tmp/out. The message is left in $err.
expect_error() {
  local parts=()
  while [ "$1" != "--" ]; do parts+=("$1"); shift; done
  shift
  local rc
  err=$(run "$@" 2>&1 >/dev/null); rc=$?
  [ $rc -ne 124 ] || fail "no answer within $limit s (a hang): $*"
  [ $rc -ne 0 ] || fail "exit code 0 for: $*"
  for p in "${parts[@]}"; do
    grep -qF -- "$p" <<<"$err" || fail "message lacks '$p': $err"
  done
  if [ -d "$tmp/out" ] && [ -n "$(find "$tmp/out" -type f)" ]; then
    fail "output written despite the error: $(find "$tmp/out" -type f)"
  fi
  echo "ok [$case_name]: $err"
}

write() { cat > "$tmp/$1"; }

# no_leftovers DIR: no temporary (*.tmp*) nor lock file under DIR.
no_leftovers() {
  local left
  left=$(find "$1" \( -name '*.tmp*' -o -name '.pkmlab-*.lock' \) 2>/dev/null)
  [ -z "$left" ] || fail "left behind: $left"
}

# Every "n" entry of a PDF's cross-reference table points at "<i> 0 obj" (offsets still valid).
pdf_xref_valid() {
  local f=$1 start bad
  start=$(tail -n 2 "$f" | head -n 1 | tr -d '\r')
  [ "$(tail -c +$((start + 1)) "$f" | head -c 4)" = "xref" ] || fail "$f: startxref $start is not an xref"
  LC_ALL=C grep -abo '^[0-9][0-9]* 0 obj' "$f" > "$tmp/objects"
  bad=$(tail -c +$((start + 1)) "$f" | LC_ALL=C awk -v objects="$tmp/objects" '
    BEGIN { while ((getline l < objects) > 0) { split(l, a, ":"); at[a[1] + 0] = a[2] } }
    NR == 2 { first = $1; count = $2; next }
    NR > 2 && NR <= count + 2 { i = first + NR - 3; ++seen
      if ($3 == "n" && at[$1 + 0] != i " 0 obj") print "entry " i " at offset " $1 + 0 }
    END { if (seen != count || count == 0) print "xref lists " seen " of " count " entries" }')
  [ -z "$bad" ] || fail "$f: $bad"
}

