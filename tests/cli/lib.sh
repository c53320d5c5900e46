# Helpers of the command-line tests (sourced). `fails` counts failures.
fails=0

# expect CODE PATTERN -- command...: runs it, checks the exit code and that stderr+stdout match PATTERN;
# each line ends with the command's wall time, so that a slow step shows in the test's log.
expect() {
  local code=$1 pattern=$2
  shift 3
  local out rc start took
  start=$EPOCHREALTIME
  out=$("$@" 2>&1)
  rc=$?
  took=$(awk -v a="$start" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.2f", b - a }')
  if [ "$rc" -ne "$code" ] || ! grep -qE -- "$pattern" <<<"$out"; then
    echo "FAIL: $* -> exit $rc (want $code) in $took s, output:"
    echo "$out" | head -5
    fails=$((fails + 1))
  else
    echo "ok:   $* -> $rc in $took s"
  fi
}
