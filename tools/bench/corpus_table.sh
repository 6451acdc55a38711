#!/usr/bin/env bash
# Markdown summary of run_corpus.sh's runs.jsonl files (docs/results.md, "Step 3 on the
# whole corpus"): one row per input, collar policy and split parts; one column per kappa
# with the vertex count and CPU seconds of a finished run (✓ = conforms and Theorem 4
# holds, ✗ = either fails), "limit in STAGE" for a run stopped by the time limit ("vertex
# limit in STAGE" when it had reached the vertex limit and was writing the partial mesh),
# "skipped" for one run_corpus.sh -x skipped, "vertex limit" or "exit N" otherwise.
#
#   tools/bench/corpus_table.sh [-k "8 4 2"] RUNS.jsonl [MORE.jsonl ...]
set -euo pipefail
kappas="8 4 2"
while getopts "k:h" opt; do
  case $opt in
    k) kappas=$OPTARG ;;
    h) sed -n '2,9p' "$0"; exit 0 ;;
    *) sed -n '2,9p' "$0" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[[ $# -gt 0 ]] || { sed -n '2,9p' "$0" >&2; exit 2; }
command -v jq > /dev/null || { echo "jq is needed" >&2; exit 2; }
ks=$(printf '%s\n' $kappas | jq -R 'tonumber' | jq -sc '.')
header="| input | policy | parts |"
rule="|---|---|---|"
for k in $kappas; do header+=" κ = $k |"; rule+="---|"; done
echo "$header"
echo "$rule"
cat "$@" | jq -rs --argjson ks "$ks" '
  def commas: tostring | if length <= 3 then . else (.[:-3] | commas) + "," + .[-3:] end;
  def cell:
    if . == null then "not run"
    elif .exit == "skipped" then "skipped"
    elif .exit == 0 then
      "\(.vertices | commas) (\(if .cpu_seconds then "\(.cpu_seconds) s" else "\(.wall_seconds * 10 | round / 10) s wall" end)) "
      + (if .conforms == true and .theorem4 == true then "✓" else "✗" end)
    elif .exit == 124 and ((.error // "") | test("vertex limit")) then
      "vertex limit in \(.stopped_in // "?")"
    elif .exit == 124 then "limit in \(.stopped_in // "?")"
    elif .exit == 1 and ((.error // "") | test("vertex limit")) then "vertex limit"
    else "exit \(.exit)" end;
  [.[] | select(.policy != null)]
  | group_by([.input, .policy, .split_parts, (.extra // "")])
  | sort_by(.[0].input, (if .[0].policy == "where-needed" then 0 else 1 end), - .[0].split_parts)
  | .[]
  | . as $g
  | "| \($g[0].input) | \($g[0].policy)\(if ($g[0].extra // "") != "" then " `\($g[0].extra)`" else "" end) | \($g[0].split_parts) | "
    + ([$ks[] as $k | ($g | map(select(.kappa == $k)) | .[0]) | cell] | join(" | ")) + " |"'
