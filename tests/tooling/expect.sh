# shellcheck shell=bash
# Sourced by the tooling tests: run a command, check its exit status and what it printed.
#   expect_fail WHAT REGEX COMMAND...   must exit non-zero and print a line matching REGEX
#   expect_pass WHAT REGEX COMMAND...   must exit 0 and print a line matching REGEX
#   stand_in DIR NAME EXIT [OUTPUT]     writes DIR/NAME, a program that prints OUTPUT, exits EXIT
#   expect_done                         exit status: 1 if any expectation failed
expect_failures=0
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

expect_() {
  local want=$1 what=$2 regex=$3 out rc
  shift 3
  out=$("$@" 2>&1)
  rc=$?
  if { [[ $want == fail && $rc -ne 0 ]] || [[ $want == pass && $rc -eq 0 ]]; } && grep -qE -- "$regex" <<<"$out"; then
    echo "ok    $what (exit $rc): $(grep -E -m1 -- "$regex" <<<"$out")"
  else
    echo "FAIL  $what: wanted $want with /$regex/, got exit $rc and:"
    sed 's/^/      /' <<<"$out" | head -n 20
    expect_failures=$((expect_failures + 1))
  fi
}
expect_fail() { expect_ fail "$@"; }
expect_pass() { expect_ pass "$@"; }

stand_in() {
  mkdir -p "$1"
  { echo '#!/bin/sh'
    [[ -z "${4:-}" ]] || printf "cat <<'END_OF_OUTPUT'\n%s\nEND_OF_OUTPUT\n" "$4"
    echo "exit $3"; } >"$1/$2"
  chmod +x "$1/$2"
}

expect_done() {
  if [[ $expect_failures -gt 0 ]]; then
    echo "$expect_failures expectations failed"
    exit 1
  fi
  echo "every expectation held"
}
