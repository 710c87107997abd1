#!/usr/bin/env bash
# Long libFuzzer runs of every reader of user files (docs/RELIABILITY.md),
# two at a time on a two-core machine. Needs the sanitizer build that
# `./dev.sh test` makes (build-asan, with AUTOCAL_FUZZ=ON).
# Usage: bench/fuzz.sh [SECONDS=600] [TARGET…]   (targets: config samples_csv joint_log result urdf configurations)
# Each target's corpus grows in build-asan/tests/fuzz/long/<target>/; a crash,
# hang or leak leaves crash-*/timeout-*/leak-* files there and is reported.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-600}"
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(config samples_csv joint_log result urdf configurations)
build=build-asan/tests/fuzz
long="$build/long"
mkdir -p "$long"
run() {
  local t=$1 seeds=(tests/fuzz/seeds/"$1")
  [ "$t" = config ] && seeds+=(samples)
  mkdir -p "$long/$t"
  (cd "$long" && ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions="$(cd ../../../.. && pwd)/tests/fuzz/lsan.supp" "../fuzz_$t" -max_total_time="$seconds" -timeout=25 -rss_limit_mb=4096 \
      -print_final_stats=1 -artifact_prefix="$t-" "$t" "${seeds[@]/#/../../../../}" > "$t.log" 2>&1) || true
  local execs rate
  execs=$(grep -m1 number_of_executed_units "$long/$t.log" | awk '{print $2}')
  rate=$(grep -m1 average_exec_per_sec "$long/$t.log" | awk '{print $2}')
  local found
  found=$(ls "$long" | grep -E "^$t-(crash|timeout|leak|oom)-" || true)
  echo "fuzz_$t: ${seconds} s, ${execs:-?} executions (${rate:-?}/s), corpus $(ls "$long/$t" | wc -l) inputs, ${found:-no crash, hang or leak}"
}
i=0
for t in "${targets[@]}"; do
  run "$t" &
  i=$((i + 1))
  if [ $((i % 2)) -eq 0 ]; then wait; fi
done
wait
