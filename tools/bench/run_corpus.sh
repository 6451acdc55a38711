#!/usr/bin/env bash
# The recorded corpus run of issue 6 (docs/results.md, "Step 3 on the whole corpus"):
# every input of ../shared/corpus (generated and real; every file goes through
# `sharpmesh convert` first, so surfaces are meshed as the PLC convert writes) meshed with
# the complete pipeline for each collar policy, split-parts setting and kappa asked for.
#
#   tools/bench/run_corpus.sh [-b BUILD_DIR] [-c CORPUS_DIR] [-o OUT_DIR] [-t SECONDS]
#                             [-m MAX_VERTICES] [-p "where-needed everywhere"]
#                             [-s "4 2"] [-k "2 4 8"] [-T THREADS] [-C] [-x]
#                             [-e "EXTRA MESH OPTIONS"] [FILE ...]
#
# Prints one JSON line per run (input, policy, split_parts, kappa, exit code, vertices,
# seconds, peak RSS, conformity, Theorem 4 counts) and writes them to OUT_DIR/runs.jsonl,
# with each run's --stats file and log in OUT_DIR. A run that exceeds SECONDS (default
# 600) is killed and recorded with exit code 124; MAX_VERTICES (default 3000000) is the
# vertex limit (exit code 1, "vertex limit" in the error). With -C, SECONDS limits CPU
# time instead (ulimit -t; wall time is still capped at 4 x SECONDS), so that a loaded
# machine does not turn a finishing run into a timeout. THREADS is passed to --threads
# (default 0: all cores). With -x, a run that timed out skips the remaining kappas of the
# same input, policy and split parts (recorded with exit code "skipped"); list the kappas
# from largest to smallest (-k "8 4 2") so that only settings which refine more than one
# that already timed out are skipped. A run that timed out before Step 2c also skips the
# other policies and kappas with the same split parts: Steps 0 to 2b depend on neither.
# EXTRA options are passed to every `sharpmesh mesh` (e.g. -e "--face-witnesses disjoint")
# and recorded in each line. FILEs (paths relative to the corpus directory) restrict the
# inputs.
set -uo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
build="$root/build/release"
corpus="$root/../shared/corpus"
out="corpus-run"
limit_s=600
max_vertices=3000000
policies="where-needed everywhere"
parts_list="4 2"
kappas="2 4 8"
skip_after_timeout=0
threads=0
cpu_limit=0
extra=""
while getopts "b:c:o:t:m:p:s:k:T:Ce:xh" opt; do
  case $opt in
    b) build=$(cd "$OPTARG" && pwd) ;;
    c) corpus=$(cd "$OPTARG" && pwd) ;;
    o) out=$OPTARG ;;
    t) limit_s=$OPTARG ;;
    m) max_vertices=$OPTARG ;;
    p) policies=$OPTARG ;;
    s) parts_list=$OPTARG ;;
    k) kappas=$OPTARG ;;
    T) threads=$OPTARG ;;
    C) cpu_limit=1 ;;
    e) extra=$OPTARG ;;
    x) skip_after_timeout=1 ;;
    h) sed -n '2,29p' "$0"; exit 0 ;;
    *) sed -n '2,29p' "$0" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))

tool="$build/tools/sharpmesh"
[[ -x "$tool" ]] || { echo "no $tool (build the sharpmesh target)" >&2; exit 2; }
command -v jq > /dev/null || { echo "jq is needed" >&2; exit 2; }
mkdir -p "$out"
runs="$out/runs.jsonl"
: > "$runs"

if [[ $# -gt 0 ]]; then
  inputs=("$@")
else
  mapfile -t inputs < <(cd "$corpus" && ls generated/*.poly real/*.{poly,smesh,off,stl,obj,mesh} 2> /dev/null | sort)
fi

for rel in "${inputs[@]}"; do
  name=$(echo "$rel" | tr '/.' '__')
  poly="$out/$name.poly"
  "$tool" convert "$corpus/$rel" -o "$poly" > "$out/$name.convert.log" 2>&1
  code=$?
  if [[ $code -ne 0 ]]; then
    msg=$(tail -n 1 "$out/$name.convert.log")
    jq -cn --arg input "$rel" --argjson exit "$code" --arg error "$msg" \
      '{input: $input, step: "convert", exit: $exit, error: $error}' | tee -a "$runs"
    continue
  fi
  declare -A early_timeout=()
  for policy in $policies; do
    for parts in $parts_list; do
      timed_out=0
      for kappa in $kappas; do
        if [[ $timed_out -eq 1 || ${early_timeout[$parts]:-0} -eq 1 ]]; then
          why="a larger kappa timed out"
          [[ ${early_timeout[$parts]:-0} -eq 1 ]] &&
            why="stages 0-2b timed out with these split parts (they depend on neither policy nor kappa)"
          jq -cn --arg input "$rel" --arg policy "$policy" --argjson parts "$parts" \
            --argjson kappa "$kappa" --arg why "$why" --arg extra "$extra" \
            '{input: $input, policy: $policy, split_parts: $parts, kappa: $kappa, extra: $extra,
              exit: "skipped", why: $why}' | tee -a "$runs"
          continue
        fi
        tag="$name.$policy.p$parts.k$kappa"
        stats="$out/$tag.json"
        rm -f "$stats"
        start=$(date +%s.%N)
        if [[ $cpu_limit -eq 1 ]]; then
          (ulimit -S -t "$limit_s"; ulimit -H -t $((limit_s + 5))
           exec /usr/bin/time -f "%M %U %S" -o "$out/$tag.rss" timeout $((4 * limit_s)) "$tool" mesh \
             "$poly" -o "$out/$tag" --collar "$policy" --split-parts "$parts" --kappa "$kappa" \
             --max-vertices "$max_vertices" --threads "$threads" --stats "$stats" $extra) \
            > "$out/$tag.log" 2>&1
          code=$?
          # SIGXCPU (152) or SIGKILL at the hard limit (137): the CPU limit was reached.
          [[ $code -eq 152 || $code -eq 137 ]] && code=124
        else
          /usr/bin/time -f "%M %U %S" -o "$out/$tag.rss" timeout "$limit_s" "$tool" mesh "$poly" \
            -o "$out/$tag" --collar "$policy" --split-parts "$parts" --kappa "$kappa" \
            --max-vertices "$max_vertices" --threads "$threads" --stats "$stats" $extra > "$out/$tag.log" 2>&1
          code=$?
        fi
        [[ $code -eq 124 && $skip_after_timeout -eq 1 ]] && timed_out=1
        end=$(date +%s.%N)
        wall=$(echo "$end - $start" | bc)
        read -r rss_kb user_s sys_s < <(tail -n 1 "$out/$tag.rss" 2> /dev/null)
        [[ $rss_kb =~ ^[0-9]+$ ]] || rss_kb=0
        cpu=$(echo "${user_s:-0} + ${sys_s:-0}" | bc)
        # The stage the run was in when it stopped (its last progress or summary line).
        stopped_in=$(grep -o "stage [0-9][a-c]*:" "$out/$tag.log" | tail -n 1 | sed 's/stage \(.*\):/\1/')
        if [[ $code -eq 124 && $skip_after_timeout -eq 1 ]]; then
          case $stopped_in in 0 | 1a | 1b | 2a | 2b) early_timeout[$parts]=1 ;; esac
        fi
        if [[ -s "$stats" ]]; then
          jq -c --arg input "$rel" --arg policy "$policy" --argjson parts "$parts" \
            --argjson kappa "$kappa" --argjson exit "$code" --argjson wall "$wall" \
            --argjson rss "$rss_kb" --argjson cpu "$cpu" --arg extra "$extra" \
            '{input: $input, policy: $policy, split_parts: $parts, kappa: $kappa, extra: $extra, exit: $exit,
              wall_seconds: $wall, cpu_seconds: $cpu, peak_rss_kb: $rss, vertices, tets,
              stages: [.stages[] | {stage, vertices, seconds}],
              conforms: .conformity.conforms,
              flat_tets_on_faces: (.conformity.flat_tets_on_faces // null),
              bad: (.theorem4.bad // null), near_collar: (.theorem4.near_collar // null),
              theorem4: .theorem4.theorem4,
              worst_ratio_not_near_collar: (.theorem4.worst_ratio_not_near_collar // null),
              error: (.error // null)}' "$stats" | tee -a "$runs"
        else
          msg=$(grep -m1 "error" "$out/$tag.log" || tail -n 1 "$out/$tag.log")
          if [[ $code -eq 124 ]]; then
            kind=wall; [[ $cpu_limit -eq 1 ]] && kind=CPU
            msg="time limit ($limit_s s $kind); last log line: $msg"
          fi
          jq -cn --arg input "$rel" --arg policy "$policy" --argjson parts "$parts" \
            --argjson kappa "$kappa" --argjson exit "$code" --argjson wall "$wall" \
            --argjson cpu "$cpu" --arg stopped_in "$stopped_in" --arg error "$msg" \
            --arg extra "$extra" \
            '{input: $input, policy: $policy, split_parts: $parts, kappa: $kappa, extra: $extra,
              exit: $exit,
              wall_seconds: $wall, cpu_seconds: $cpu, stopped_in: $stopped_in,
              error: $error}' | tee -a "$runs"
        fi
      done
    done
  done
done
