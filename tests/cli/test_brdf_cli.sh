#!/usr/bin/env bash
# Command-line contract of `brdf` (../shared/docs/interfaces.md): exit codes 0 / 2 / 1 and messages
# that name the problem. Usage: test_brdf_cli.sh BIN_DIR
set -u
bin="$1/brdf"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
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

expect 0 "train" -- "$bin" --help
expect 0 "--materials" -- "$bin" train --help
expect 0 "MODEL" -- "$bin" info --help
expect 2 "subcommand" -- "$bin"
expect 2 "--out" -- "$bin" train --builtin 3
expect 2 "exactly one of" -- "$bin" train --builtin 3 --materials "$tmp" --out "$tmp/x.model"
expect 2 "no such material" -- "$bin" train --materials "$tmp/none" --out "$tmp/x.model"
expect 2 "at least 2 materials" -- "$bin" train --builtin 1 --out "$tmp/x.model"
expect 2 "not among the given materials" -- "$bin" train --builtin 4 --holdout paper10 --out "$tmp/x.model"
expect 2 "the only split" -- "$bin" train --builtin 4 --split halves --out "$tmp/x.model"
expect 2 "cannot open model" -- "$bin" info "$tmp/missing.model"
printf 'not a model at all, just text that is long enough to read a header from..........' >"$tmp/text.model"
expect 2 "text.model.*(header alone|magic)" -- "$bin" info "$tmp/text.model"

# A small built-in model: train, inspect, and a truncated copy is refused.
expect 0 "components    20" -- "$bin" train --builtin 7 --seed 3 --out "$tmp/b7.model"
expect 0 "builtin-006-satin" -- "$bin" info "$tmp/b7.model"
expect 0 "cumulative" -- "$bin" info "$tmp/b7.model"
head -c 100000 "$tmp/b7.model" >"$tmp/cut.model"
expect 2 "cut.model.*truncated" -- "$bin" info "$tmp/cut.model"
# Same seed, same file: training is deterministic.
"$bin" train --builtin 7 --seed 3 --out "$tmp/b7b.model" >/dev/null
if cmp -s "$tmp/b7.model" "$tmp/b7b.model"; then echo "ok:   deterministic model file"; else
  echo "FAIL: the same training gave different model files"; fails=$((fails + 1)); fi

echo "$fails failed"
[ "$fails" -eq 0 ]
