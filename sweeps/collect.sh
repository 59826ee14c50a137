#!/usr/bin/env bash
# Copies a campaign's finished run folders into results/PRESET/runs, without what is too big or too local to commit
# (checkpoint.pt, run.lock, herlab.log), and prints each run's status, final success (its last evaluation) and,
# where it has one, its final test (the final policy's own test episodes), so that nothing is copied unseen.
# SRC::NAME copies one run folder under another name (a run that serves two presets, e.g. her_vs_ddpg's Push her
# arm as strategies' `future`).
#   usage: sweeps/collect.sh results/PRESET SWEEP_DIR... [-- SRC_RUN_DIR::NAME ...]
set -euo pipefail
if [ "$#" -lt 2 ]; then
  echo "usage: sweeps/collect.sh results/PRESET SWEEP_DIR... [-- SRC_RUN_DIR::NAME ...]" >&2
  exit 2
fi
dest="$1/runs"
shift
mkdir -p "$dest"

copy() {  # copy RUN_DIR NAME
  if [ ! -f "$1/run.json" ]; then
    echo "collect: $1 is not a run folder (no run.json)" >&2
    exit 1
  fi
  rm -rf "${dest:?}/$2"
  cp -r "$1" "$dest/$2"
  rm -f "$dest/$2/checkpoint.pt" "$dest/$2/run.lock" "$dest/$2/herlab.log"
  python3 -c 'import json, sys; i = json.load(open(sys.argv[1])); t = i.get("final_test"); print("%s: %s, %s epochs, final success %s%s" % (sys.argv[2], i["status"], i.get("epochs_completed"), i.get("final_success_rate"), "" if not t else ", final test %s over %s episodes" % (t.get("success_rate"), t.get("episodes"))))' \
    "$dest/$2/run.json" "$2"
}

while [ "$#" -gt 0 ] && [ "$1" != "--" ]; do
  for run in $(find "$1" -name run.json -printf '%h\n' | sort); do
    copy "$run" "$(basename "$run")"
  done
  shift
done
[ "$#" -gt 0 ] && shift
for pair in "$@"; do
  copy "${pair%%::*}" "${pair##*::}"
done
