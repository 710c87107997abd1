#!/usr/bin/env bash
# A Monte Carlo of one kind of bench/harsh_world.sh (default: the harsh
# preset): the same true rig rendered with DRAWS recording seeds, each
# tracked and calibrated by `autocal run`, then bench/mc_truth.py on the
# results: per free parameter, the mean error in reported std and the
# empirical std against the reported one. About 40 s a draw on two cores.
#
#   bench/harsh_mc.sh OUT [DRAWS [KIND]]     (default: 20 draws of harsh)
#   AUTOCAL=… and REUSE=1 as for bench/harsh_world.sh
#   VARY=plan bench/harsh_mc.sh …           each draw also plans its own configurations (plan
#                                          seed 3 + k − 1 for draw k): the spread then holds
#                                          the error each configuration keeps from draw to draw
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:?usage: bench/harsh_mc.sh OUT [DRAWS [KIND]]}
draws=${2:-20}
kind=${3:-harsh}
mkdir -p "$out"
results=()
for ((k = 1; k <= draws; ++k)); do
  plan_seed=3
  [ "${VARY:-}" = plan ] && plan_seed=$((k + 2))
  SEED=$k PLAN_SEED=$plan_seed "$root/bench/harsh_world.sh" "$out/draw$k" "$kind" | sed "s/^/draw $k: /"
  results+=("$out/draw$k/$kind/run/result.yaml")
done
/usr/bin/python3 "$root/bench/mc_truth.py" "$out/draw1/$kind/truth.yaml" "${results[@]}"
