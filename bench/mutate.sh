#!/usr/bin/env bash
# The whole command under mutated input, at scale (docs/RELIABILITY.md): the
# mutation test of tests/app/mutation_test.cc with CASES cases (default 1200)
# — sample configs and a samples CSV with flipped bytes, deleted, duplicated
# and swapped lines, awkward numbers and truncation — each through `check`
# and `calibrate`, which must exit 0, 1 or 2 and never write a usable result
# that is not one.
# Usage: bench/mutate.sh [CASES=1200] [BUILD_DIR=build]
set -euo pipefail
cd "$(dirname "$0")/.."
cases="${1:-1200}"
build="${2:-build}"
start=$(date +%s)
# A copy of the binary, so that a rebuild meanwhile does not change what is tested.
copy="$(mktemp -d)"
trap 'rm -rf "$copy"' EXIT
cp "$build/app/autocal" "$copy/autocal"
AUTOCAL_UNDER_TEST="$copy/autocal" AUTOCAL_MUTATION_CASES="$cases" "$build/tests/app_tests" --gtest_filter='Mutation.*' \
  > "$copy/log.txt" 2>&1 || true
grep -E "cases:|FAILED|OK \]" "$copy/log.txt" || true
grep -A12 "Failure" "$copy/log.txt" | head -80 || true
echo "$cases cases in $(( $(date +%s) - start )) s ($build)"
