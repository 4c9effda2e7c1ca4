#!/usr/bin/env bash
# Runs every benchmark executable in DIR (default build/release/bench), one after the other,
# each with ARGS; stops at the first failure. Used by `make bench`.
set -euo pipefail
dir=${1:-build/release/bench}
shift || true
mapfile -t benches < <(find "$dir" -maxdepth 1 -type f -executable 2>/dev/null | sort)
if ((${#benches[@]} == 0)); then
  echo "run-bench: no benchmark executables in $dir (is bench/ populated and DD_OPT_BUILD_BENCH on?)" >&2
  exit 1
fi
for b in "${benches[@]}"; do
  echo "+ $b $*"
  "$b" "$@"
done
