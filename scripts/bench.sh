#!/usr/bin/env bash
# The benchmarks of docs/performance.md, one subcommand each (scripts/bench/SUBCOMMAND.sh holds it;
# they share scripts/common.sh). The binaries come from $ARCHDEM_BUILD (default build/ in the tree).
# Wall figures on a shared machine are noisy.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/common.sh"
subcommands=(step collapse lammps ratio scaling)
for sub in "${subcommands[@]}"; do source "$here/bench/$sub.sh"; done

usage() {
  echo "usage: scripts/bench.sh SUBCOMMAND [ARGS...]   (binaries from \$ARCHDEM_BUILD, default $ARCHDEM_ROOT/build)"
  for sub in "${subcommands[@]}"; do
    local u=bench_${sub}_usage a=bench_${sub}_about
    printf "  %-48s %s\n" "${!u}" "${!a}"
  done
  echo "scripts/bench.sh SUBCOMMAND --help prints what the subcommand measures."
}
# The comment block at the top of scripts/bench/SUBCOMMAND.sh, which says what it measures.
subcommand_help() {
  local u=bench_${1}_usage
  echo "usage: scripts/bench.sh ${!u}"
  echo
  sed -n '1,/^[^#]/ s/^# \{0,1\}//p' "$here/bench/$1.sh"
}

case ${1:-} in
-h | --help) usage ;;
step | collapse | lammps | ratio | scaling)
  sub=$1
  shift
  if [[ ${1:-} == -h || ${1:-} == --help ]]; then subcommand_help "$sub"; else "bench_$sub" "$@"; fi
  ;;
*)
  [[ -n ${1:-} ]] && echo "bench.sh: unknown subcommand '$1'" >&2
  usage >&2
  exit 2
  ;;
esac
