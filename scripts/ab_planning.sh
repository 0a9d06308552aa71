#!/bin/bash
# Two checkouts' planning times, alternating runs on the same problems (a machine whose speed
# drifts between runs is then compared within each pair); per problem the minimum over the
# repetitions, then median / p90 / worst and the new/old ratios.
#   git archive <old commit> | tar -x -C /tmp/old
#   bash scripts/ab_planning.sh /tmp/old . [planner] [repetitions]
# Each run takes the CPU lock (/tmp/cpu.lock), so other locked jobs keep out of the timing.
set -euo pipefail
OLD=$(cd "$1" && pwd); NEW=$(cd "$2" && pwd); PLANNER=${3:-irrt}; REPS=${4:-3}
HERE=$(cd "$(dirname "$0")" && pwd)
PY=${PYTHON:-$HERE/../.venv/bin/python}
TMP=$(mktemp -d)
for r in $(seq "$REPS"); do
  for side in old new; do
    dir=$OLD; [ "$side" = new ] && dir=$NEW
    (cd "$dir" && PYTHONPATH=$dir flock /tmp/cpu.lock "$PY" "$HERE/plan_times.py" "$PLANNER" \
      > "$TMP/${side}_$r.json")
  done
done
"$PY" - "$TMP" "$REPS" <<'PY'
import json, sys
import numpy as np
tmp, reps = sys.argv[1], int(sys.argv[2])
best = {}
for side in ("old", "new"):
    runs = [json.load(open(f"{tmp}/{side}_{r}.json")) for r in range(1, reps + 1)]
    wall = np.array([[np.nan if x[0] is None else x[0] for x in run] for run in runs])
    best[side] = w = np.nanmin(wall, axis=0)
    print(f"{side}: solved {int(np.sum(~np.isnan(w)))}, per-problem min over {reps} runs: median "
          f"{np.nanmedian(w):.2f} ms, p90 {np.nanpercentile(w, 90):.1f} ms, worst {np.nanmax(w):.1f} ms")
o, n = best["old"], best["new"]
print(f"new/old: ratio of medians {np.nanmedian(n) / np.nanmedian(o):.3f}, "
      f"of sums {np.nansum(n) / np.nansum(o):.3f}")
PY
rm -rf "$TMP"
