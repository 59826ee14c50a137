#!/usr/bin/env bash
# One lane of a campaign: takes the first command of QUEUE that no lane has taken yet, runs it in the current
# folder, and repeats until every command is taken. Start one lane per run you want at a time (two on two cores),
# from the campaign's folder, with the Python that should run herlab first on PATH. Lanes started in one folder
# share its QUEUE-name.taken (the taken commands' line numbers, under a lock), so no two run the same line; delete
# it to go through the queue again: herlab resumes each run from its checkpoint and skips the complete ones.
# QUEUE holds one shell command a line; blank lines and lines starting with # are skipped. A line that names
# algo.precision=bfloat16 is left untaken, with a line in the log that says so, where this CPU has no native
# bfloat16 (herlab refuses it there: herlab.precision.native_bfloat16), for a lane on a CPU that has it.
#   usage: cd CAMPAIGN_FOLDER && nohup REPO/sweeps/lane.sh REPO/sweeps/campaign.txt >> lane1.log 2>&1 &
set -u
queue="$(realpath "$1")"
taken="$PWD/$(basename "$queue").taken"
touch "$taken"
# Acting's small numpy products run fastest on one BLAS thread beside another lane (herlab/__init__.py says why).
export OPENBLAS_NUM_THREADS=1
native_bfloat16="$(python -c 'from herlab.precision import native_bfloat16; print(int(native_bfloat16()))')" || exit 1

next_line() {
  local number=0 line
  while IFS= read -r line || [ -n "$line" ]; do
    number=$((number + 1))
    case "$line" in ''|'#'*) continue ;; esac
    if [ "$native_bfloat16" != 1 ] && [[ "$line" == *"algo.precision=bfloat16"* ]]; then
      echo "[$(date -u +%FT%TZ)] skip line $number: algo.precision=bfloat16 needs a CPU with native bfloat16 (AMX or AVX512-BF16), which this one lacks" >&2
      continue
    fi
    if ! grep -qx "$number" "$taken"; then
      echo "$number" >> "$taken"
      printf '%s\n' "$line"
      return 0
    fi
  done < "$queue"
  return 1
}

while true; do
  command="$(flock "$taken.lock" bash -c "$(declare -f next_line); queue='$queue' taken='$taken' native_bfloat16='$native_bfloat16' next_line")" || break
  echo "[$(date -u +%FT%TZ)] start: $command"
  bash -c "$command"
  status=$?
  echo "[$(date -u +%FT%TZ)] exit $status: $command"
done
echo "[$(date -u +%FT%TZ)] queue done"
