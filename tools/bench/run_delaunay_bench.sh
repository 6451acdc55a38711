#!/usr/bin/env bash
# Interleaved runs of the Delaunay benchmark, and their medians (docs/benchmarks.md).
#
#   tools/bench/run_delaunay_bench.sh [-b BUILD_DIR] [-n RUNS] [-o FILE.jsonl] [-- DELAUNAY_OPTIONS]
#       RUNS times (default 5) `sharpmesh-bench delaunay DELAUNAY_OPTIONS --repeat 1`, each
#       of which builds with sharpmesh, then TetGen, then CGAL: the three alternate, so a
#       slow spell of the (shared, noisy) machine hits all of them. Prints each run's
#       wall and CPU seconds (TetGen: CPU only, it reports nothing else), then the
#       medians of seconds and bytes/tet per engine and the ratios; the JSON lines are
#       kept in FILE.jsonl if -o is given.
#   tools/bench/run_delaunay_bench.sh -c [-b BUILD_DIR] [-- DELAUNAY_OPTIONS]
#       Callgrind instruction counts over construction only, per finite tet, for
#       sharpmesh, CGAL and TetGen (TetGen: inclusive count of its
#       tetgenmesh::incrementaldelaunay, i.e. sorting + insertion, no file reading).
#
# BUILD_DIR defaults to build/release (the release preset) under the repository root.
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
build="$root/build/release"
runs=5
out=""
callgrind=0
while getopts "b:n:o:ch" opt; do
  case $opt in
    b) build=$(cd "$OPTARG" && pwd) ;;
    n) runs=$OPTARG ;;
    o) out=$OPTARG ;;
    c) callgrind=1 ;;
    h) sed -n '2,17p' "$0"; exit 0 ;;
    *) sed -n '2,17p' "$0" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[[ "${1:-}" == "--" ]] && shift

bench="$build/tools/sharpmesh-bench"
cgal="$build/tools/sharpmesh-bench-cgal"
[[ -x "$bench" ]] || { echo "no $bench (build the sharpmesh_bench target)" >&2; exit 2; }

# field ENGINE KEY < json-line: the number KEY of the object "ENGINE" (not of its nested
# objects), or nan.
field() {
  awk -v eng="\"$1\":{" -v key="\"$2\":" '{
    i = index($0, eng); if (!i) { print "nan"; next }
    s = substr($0, i + length(eng)); depth = 0; quoted = 0; obj = ""
    for (k = 1; k <= length(s); ++k) {          # the object body, nested objects blanked
      c = substr(s, k, 1)
      if (quoted) { if (c == "\\") { ++k; c = "" } else if (c == "\"") quoted = 0 }
      else if (c == "\"") quoted = 1
      else if (c == "{" || c == "[") ++depth
      else if (c == "}" || c == "]") { if (depth == 0) break; --depth; if (depth == 0) c = "" }
      if (depth == 0) obj = obj c
    }
    j = index(obj, key); if (!j) { print "nan"; next }
    v = substr(obj, j + length(key)); if (match(v, /^-?[0-9][0-9.eE+-]*/)) print substr(v, 1, RLENGTH); else print "nan"
  }'
}
median() { sort -g | awk '{ v[NR] = $1 } END { if (!NR) print "nan"; else if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

if (( callgrind )); then
  command -v valgrind >/dev/null || { echo "valgrind not found" >&2; exit 2; }
  tmp=$(mktemp -d "${TMPDIR:-/tmp}/sharpmesh-cg.XXXXXX")
  trap 'rm -rf "$tmp"' EXIT
  vg=(valgrind --tool=callgrind --collect-atstart=no)
  totals() { awk '/^totals:/ { print $2 }' "$1"; }
  fail() { echo "$1 failed under callgrind:" >&2; tail -n 30 "$2" >&2; exit 1; }
  line=$("${vg[@]}" --callgrind-out-file="$tmp/sm.cg" "$bench" delaunay "$@" --no-peers --callgrind \
         --save-points "$tmp/p.bin" --save-node "$tmp/p.node" 2>"$tmp/sm.log") || fail sharpmesh-bench "$tmp/sm.log"
  tets=$(field sharpmesh tets <<<"$line")
  ir=$(totals "$tmp/sm.cg")
  printf '%-10s %14s %12s %10s\n' engine instructions tets 'Ir/tet'
  printf '%-10s %14s %12s %10.0f\n' sharpmesh "$ir" "$tets" "$(awk -v a="$ir" -v b="$tets" 'BEGIN { print a / b }')"
  if [[ -x "$cgal" ]]; then
    cline=$("${vg[@]}" --callgrind-out-file="$tmp/cgal.cg" "$cgal" --input "$tmp/p.bin" --callgrind 2>"$tmp/cgal.log") ||
      fail sharpmesh-bench-cgal "$tmp/cgal.log"
    ctets=$(awk -F'"tets":' '{ split($2, a, /[,}]/); print a[1] }' <<<"$cline")
    cir=$(totals "$tmp/cgal.cg")
    printf '%-10s %14s %12s %10.0f\n' cgal "$cir" "$ctets" "$(awk -v a="$cir" -v b="$ctets" 'BEGIN { print a / b }')"
  fi
  if command -v tetgen >/dev/null; then
    "${vg[@]}" --callgrind-out-file="$tmp/tetgen.cg" '--toggle-collect=tetgenmesh::incrementaldelaunay(long&)' \
      tetgen -NEF "$tmp/p.node" >"$tmp/tetgen.txt" 2>"$tmp/tetgen.log" || fail tetgen "$tmp/tetgen.log"
    ttets=$(awk '/Mesh tetrahedra:/ { print $3 }' "$tmp/tetgen.txt")
    tir=$(totals "$tmp/tetgen.cg")
    printf '%-10s %14s %12s %10.0f\n' tetgen "$tir" "$ttets" "$(awk -v a="$tir" -v b="$ttets" 'BEGIN { print a / b }')"
  fi
  exit 0
fi

lines=()
printf '%-4s %11s %11s %11s %11s %11s\n' run sm_wall sm_cpu tetgen_cpu cgal_wall cgal_cpu
for ((r = 1; r <= runs; ++r)); do
  line=$("$bench" delaunay "$@" --repeat 1)
  lines+=("$line")
  printf '%-4s %11.4f %11.4f %11.4f %11.4f %11.4f\n' "$r" "$(field sharpmesh seconds <<<"$line")" \
    "$(field sharpmesh cpu_seconds <<<"$line")" "$(field tetgen cpu_seconds <<<"$line")" \
    "$(field cgal seconds <<<"$line")" "$(field cgal cpu_seconds <<<"$line")"
done
[[ -n "$out" ]] && printf '%s\n' "${lines[@]}" >"$out"

med() { for l in "${lines[@]}"; do field "$1" "$2" <<<"$l"; done | grep -v nan | median; }
echo "medians over $runs interleaved runs (TetGen reports CPU time only):"
printf '  %-10s %9s %9s %10s %10s %15s\n' engine wall_s cpu_s tets bytes/tet peak_bytes/tet
for e in sharpmesh tetgen cgal; do
  printf '  %-10s %9.4f %9.4f %10s %10.1f %15.1f\n' "$e" "$(med $e seconds)" "$(med $e cpu_seconds)" \
    "$(field $e tets <<<"${lines[0]}")" "$(med $e bytes_per_tet)" "$(med $e peak_bytes_per_tet)"
done
awk -v s="$(med sharpmesh seconds)" -v sc="$(med sharpmesh cpu_seconds)" -v tc="$(med tetgen cpu_seconds)" \
    -v c="$(med cgal seconds)" -v cc="$(med cgal cpu_seconds)" 'BEGIN {
  if (tc + 0 > 0) printf "  sharpmesh/tetgen cpu  %.3f\n", sc / tc
  if (c + 0 > 0)  printf "  sharpmesh/cgal wall   %.3f\n", s / c
  if (cc + 0 > 0) printf "  sharpmesh/cgal cpu    %.3f\n", sc / cc }'
