#!/usr/bin/env bash
# Runs every 3D scene script of the original DOT code (shared/data/dot-scenes, recursively, the
# 2D/ folder excluded) through `dd_opt simulate`, shortened to FRAMES frames, and prints one line
# per scene: frames that met the CN target, s/frame, iterations/frame.
#   scripts/run-dot-scenes.sh [DATA_DIR=../shared/data] [FRAMES=3] [OUT=out/dot-scenes]
set -euo pipefail
data=${1:-../shared/data}
frames=${2:-3}
out=${3:-out/dot-scenes}
bin=${DD_OPT_BIN:-./build/release/apps/dd_opt}
status=0
while IFS= read -r script; do
  name=${script#"$data/dot-scenes/"}
  dir="$out/${name%.txt}"
  mkdir -p "$(dirname "$dir")"
  if "$bin" simulate "$script" --mesh-dir "$data/tet" --frames "$frames" --out "$dir" --quiet --no-pictures \
       >"$dir.log" 2>&1; then
    tail -n 2 "$dir.log" | head -n 1 | sed "s|^|$name: |"
  else
    status=1
    echo "$name: FAILED ($(tail -n 1 "$dir.log"))"
  fi
done < <(find "$data/dot-scenes" -name '*.txt' -not -path '*/2D/*' | sort)
exit $status
