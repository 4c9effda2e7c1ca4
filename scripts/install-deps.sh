#!/usr/bin/env bash
# Installs the Debian (bookworm) packages dd_opt needs and selects OpenBLAS as the system
# BLAS/LAPACK. Idempotent: prints nothing and exits 0 when everything is already in place.
#
#   scripts/install-deps.sh          # as root: installs what is missing; otherwise prints the
#                                    # sudo line to run and exits 1
#   scripts/install-deps.sh --bench  # also what only `make bench-huge` needs (TetGen, which
#                                    # generates its million-tet mesh)
#
# Nothing is downloaded at configure or build time; these packages are the only dependencies.
set -euo pipefail

packages=(
  make g++ cmake ninja-build
  libeigen3-dev libsuitesparse-dev libmetis-dev libtbb-dev libceres-dev
  doctest-dev nlohmann-json3-dev libcli11-dev libfmt-dev libopenblas-dev libpng-dev
  clang-14 libclang-rt-14-dev
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
  libspectra-dev
)
case "${1:-}" in
  "") ;;
  --bench) packages+=(tetgen) ;;
  *) echo "install-deps: unknown argument '$1' (the only one is --bench)" >&2; exit 2 ;;
esac

say() { echo "install-deps: $*" >&2; }

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Abbrev}' "$p" 2>/dev/null || true)
  [[ $status == ii* ]] || missing+=("$p")
done

is_root() { [[ $(id -u) -eq 0 ]]; }

if ((${#missing[@]})); then
  if ! is_root; then
    say "missing packages: ${missing[*]}"
    echo "Run:  sudo apt-get update && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends ${missing[*]}" >&2
    echo "then run this script again (as root it also selects OpenBLAS)." >&2
    exit 1
  fi
  say "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# ---- OpenBLAS as the libblas.so.3 / liblapack.so.3 provider ------------------------------------
# Debian's CHOLMOD calls whatever BLAS the alternatives select; libceres-dev pulls in serial
# ATLAS, and OpenBLAS makes the factorizations 1.5-2x faster.
if command -v dpkg-architecture >/dev/null 2>&1; then
  multiarch=$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null)
else
  multiarch=$(gcc -dumpmachine)
fi

for lib in libblas liblapack; do
  alt="$lib.so.3-$multiarch"
  query=$(update-alternatives --query "$alt" 2>/dev/null) || { say "no alternative $alt (is libopenblas-dev installed?)"; exit 1; }
  current=$(sed -n 's/^Value: //p' <<<"$query")
  [[ $current == */openblas*/* ]] && continue
  # Prefer the pthread flavour (Debian's default for libopenblas-dev), else any OpenBLAS one.
  candidates=$(sed -n 's/^Alternative: //p' <<<"$query" | grep '/openblas' || true)
  want=$(grep -m1 '/openblas-pthread/' <<<"$candidates" || head -n1 <<<"$candidates")
  if [[ -z $want ]]; then
    say "no OpenBLAS provider registered for $alt"
    exit 1
  fi
  if is_root; then
    say "selecting $want for $alt"
    update-alternatives --quiet --set "$alt" "$want"
  else
    # Only a performance issue: warn, do not fail.
    say "warning: $alt points to ${current:-nothing}; for 1.5-2x faster factorizations run:"
    echo "  sudo update-alternatives --set $alt $want" >&2
  fi
done
