#!/usr/bin/env bash
# Runs every libFuzzer harness of tests/fuzz for a bounded time (issue #17):
#
#   scripts/fuzz.sh [SECONDS_EACH] [WORK_DIR]      (default 60 s each, /tmp/oad2d-fuzz)
#
# Builds build-fuzz/ with Debian's clang (-DOAD2D_FUZZ=ON: ASan + UBSan + libFuzzer) when
# needed, runs the harnesses two at a time from their seeds (read only: tests/fuzz/corpus/<name>/,
# or the parser's own test data; finds go to WORK_DIR/corpus/<name>/), with a 10 s per-input timeout
# and a 2 GiB memory limit (so that a small input that makes us allocate gigabytes counts as a
# bug), and prints one line per harness: runs, executions per second, corpus size, crashes.
# A crash, hang or out-of-memory input is written to WORK_DIR/artifacts/<name>/ and makes the
# script exit 1; each one found becomes a regression test.
set -uo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-60}
work=${2:-/tmp/oad2d-fuzz}
build="$here/build-fuzz"
harnesses=(npy npz ntu_skeleton bvh humanml3d_text manifest)

if [[ ! -f $build/build.ninja ]]; then
  CC=clang CXX=clang++ cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DOAD2D_FUZZ=ON -DOAD2D_BUILD_TESTS=OFF -DOAD2D_BUILD_BENCH=OFF >/dev/null || exit 2
fi
ninja -C "$build" "${harnesses[@]/#/fuzz_}" >/dev/null || exit 2

# Where each harness's seeds are: the parsers' test data where the tests have some.
seeds_of() {
  case $1 in
    ntu_skeleton) echo "$here/tests/data/ntu" ;;
    bvh) echo "$here/tests/data/bvh" ;;
    *) echo "$here/tests/fuzz/corpus/$1" ;;
  esac
}

run_one() {  # NAME
  local name=$1
  mkdir -p "$work/corpus/$name" "$work/artifacts/$name"
  "$build/tests/fuzz/fuzz_$name" "$work/corpus/$name" "$(seeds_of "$name")" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$work/artifacts/$name/" >"$work/$name.log" 2>&1
  local rc=$?
  local runs execs
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/$name.log" | grep -o '[0-9]*$')
  execs=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$work/$name.log" | grep -o '[0-9]*$')
  local found
  found=$(find "$work/artifacts/$name" -type f | wc -l)
  printf '%-16s exit %d, %s runs, %s execs/s, corpus %s files, %s crash/hang/oom inputs (log %s)\n' \
    "$name" "$rc" "${runs:-?}" "${execs:-?}" "$(find "$work/corpus/$name" -type f | wc -l)" "$found" "$work/$name.log"
}

status=0
for ((i = 0; i < ${#harnesses[@]}; i += 2)); do
  run_one "${harnesses[i]}" &
  if ((i + 1 < ${#harnesses[@]})); then run_one "${harnesses[i + 1]}" & fi
  wait
done
if find "$work/artifacts" -type f | grep -q .; then status=1; fi
exit $status
