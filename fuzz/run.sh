#!/usr/bin/env bash
# Runs the reader fuzzers of build/fuzz (preset `fuzz`) and summarises them, one line each:
#
#   fuzz/run.sh [--runs N] [--time S] [--max-len BYTES] [--keep] [FUZZER...]
#
# --runs: executions per fuzzer (libFuzzer -runs; default 10000); --time: wall-clock cap per
# fuzzer in seconds (-max_total_time; 0 = none; default 60); --max-len: the largest input
# (default 16384; longer seed files are cut to it); --keep: keep the inputs found by earlier runs
# (build/fuzz/run/NAME/found) instead of starting from the seeds. FUZZER names default to all.
# Seeds: fuzz/corpus/NAME plus, when present, matching files of data/ and ../shared/data (their
# first max-len bytes). A fuzzer passes when libFuzzer exits 0 with no sanitizer report; a crash,
# leak, timeout (-timeout=10 s per input), out-of-memory (-rss_limit_mb=2048), uncaught exception
# or sanitizer report fails it, and its log and reproducer stay in build/fuzz/run/NAME/. Exits 1
# if any fuzzer failed. Reproduce with: build/fuzz/fuzz/NAME_fuzzer build/fuzz/run/NAME/crash-…
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

runs=10000 time_s=60 max_len=16384 keep=0
all=(msh tetgen obj off scene_json dot_script checkpoint handles slab_rule)
names=()
while (($#)); do
  case $1 in
    --runs) runs=$2; shift 2 ;;
    --time) time_s=$2; shift 2 ;;
    --max-len) max_len=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) names+=("$1"); shift ;;
  esac
done
((${#names[@]})) || names=("${all[@]}")

bin_dir=build/fuzz/fuzz
data_dirs=()
for d in data ../shared/data; do [[ -d $d ]] && data_dirs+=("$d"); done

# find(1) name patterns of the data files that seed each fuzzer.
patterns() {
  case $1 in
    msh) echo "*.msh" ;;
    tetgen) echo "*.node" ;;
    obj) echo "*.obj" ;;
    off) echo "*.off" ;;
    scene_json) echo "*.json" ;;
    dot_script) echo "*DOT*.txt *ADMM*.txt *GSDD*.txt *LBFGS*.txt *Newton*.txt" ;;
    handles) echo "*constraints*.txt *handles*.txt" ;;
    *) echo "" ;;
  esac
}

# Copies the first max_len bytes of each matching data file into $2 (a TetGen .node gets its
# .ele appended after the fuzzer's separator line).
gather_seeds() {
  local name=$1 out=$2 p f i=0
  ((${#data_dirs[@]})) || return 0
  for p in $(patterns "$name"); do
    while IFS= read -r -d '' f; do
      i=$((i + 1))
      if [[ $name == tetgen ]]; then
        { head -c "$max_len" "$f"; printf '\n#--ele--\n'; head -c "$max_len" "${f%.node}.ele" 2>/dev/null || true; } >"$out/$i"
      else
        head -c "$max_len" "$f" >"$out/$i"
      fi
    done < <(find "${data_dirs[@]}" -type f -name "$p" -print0 2>/dev/null)
  done
}

passed=0 failed=0 failures=()
for name in "${names[@]}"; do
  exe=$bin_dir/${name}_fuzzer
  work=build/fuzz/run/$name
  if [[ ! -x $exe ]]; then
    echo "fuzz: $name: FAILED ($exe not built: make build-fuzz)"
    failed=$((failed + 1)) failures+=("$name")
    continue
  fi
  ((keep)) || rm -rf "$work"
  rm -rf "$work/seeds" "$work"/crash-* "$work"/leak-* "$work"/timeout-* "$work"/oom-* "$work"/slow-unit-*
  mkdir -p "$work/found" "$work/seeds"
  gather_seeds "$name" "$work/seeds"
  log=$work/log.txt
  start=$SECONDS
  rc=0
  ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$exe" -runs="$runs" -max_total_time="$time_s" -timeout=10 -rss_limit_mb=2048 -max_len="$max_len" \
    -print_final_stats=1 -artifact_prefix="$work/" "$work/found" "fuzz/corpus/$name" "$work/seeds" \
    >"$log" 2>&1 || rc=$?
  elapsed=$((SECONDS - start))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n1)
  execs=${execs:-?}
  report=$(grep -m1 -E 'ERROR: (AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|libFuzzer)|runtime error:|==[0-9]+== ?ERROR|deadly signal|uncaught exception|terminate called' "$log" || true)
  if ((rc == 0)) && [[ -z $report ]]; then
    echo "fuzz: $name: $execs executions in ${elapsed}s, passed"
    passed=$((passed + 1))
  else
    echo "fuzz: $name: $execs executions in ${elapsed}s, FAILED (exit $rc${report:+: $report}); log: $log"
    grep -A12 -m1 -E 'ERROR:|runtime error:|deadly signal|terminate called' "$log" | sed 's/^/  /' || tail -n 25 "$log" | sed 's/^/  /'
    ls "$work"/crash-* "$work"/leak-* "$work"/timeout-* "$work"/oom-* 2>/dev/null | sed 's/^/  reproducer: /' || true
    failed=$((failed + 1)) failures+=("$name")
  fi
done
echo "$passed passed, $failed failed"
((failed == 0))
