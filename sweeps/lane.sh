#!/usr/bin/env bash
# One lane of a campaign: takes the first command of QUEUE that no lane has taken yet, runs it in the current
# folder, and repeats until every command is taken. Start one lane per run you want at a time (two on two cores),
# from the campaign's folder, with the Python that should run herlab first on PATH. Lanes started in one folder
# share its QUEUE-name.taken (the taken commands' line numbers, under a lock), so no two run the same line; delete
# it to go through the queue again: herlab resumes each run from its checkpoint and skips the complete ones.
# QUEUE holds one shell command a line; blank lines and lines starting with # are skipped.
#   usage: cd CAMPAIGN_FOLDER && nohup REPO/sweeps/lane.sh REPO/sweeps/campaign.txt >> lane1.log 2>&1 &
set -u
queue="$(realpath "$1")"
taken="$PWD/$(basename "$queue").taken"
touch "$taken"
# Acting's small numpy products run fastest on one BLAS thread beside another lane (herlab/__init__.py says why).
export OPENBLAS_NUM_THREADS=1

next_line() {
  local number=0 line
  while IFS= read -r line || [ -n "$line" ]; do
    number=$((number + 1))
    case "$line" in ''|'#'*) continue ;; esac
    if ! grep -qx "$number" "$taken"; then
      echo "$number" >> "$taken"
      printf '%s\n' "$line"
      return 0
    fi
  done < "$queue"
  return 1
}

while true; do
  command="$(flock "$taken.lock" bash -c "$(declare -f next_line); queue='$queue' taken='$taken' next_line")" || break
  echo "[$(date -u +%FT%TZ)] start: $command"
  bash -c "$command"
  status=$?
  echo "[$(date -u +%FT%TZ)] exit $status: $command"
done
echo "[$(date -u +%FT%TZ)] queue done"
