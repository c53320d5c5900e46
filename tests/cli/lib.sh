# Helpers of the command-line tests (sourced). `fails` counts failures.
fails=0

# expect CODE PATTERN -- command...: runs it, checks the exit code and that stderr+stdout match PATTERN.
expect() {
  local code=$1 pattern=$2
  shift 3
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  if [ "$rc" -ne "$code" ] || ! grep -qE -- "$pattern" <<<"$out"; then
    echo "FAIL: $* -> exit $rc (want $code), output:"
    echo "$out" | head -5
    fails=$((fails + 1))
  else
    echo "ok:   $* -> $rc"
  fi
}
