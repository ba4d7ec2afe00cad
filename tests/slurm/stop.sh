#!/usr/bin/env bash
# Stop the daemons tests/slurm/start.sh started (their PIDs are in STATE_DIR/started.pids), newest first.
set -uo pipefail
state=$(realpath -m "${1:?usage: stop.sh STATE_DIR}")
for pid in $(tac "$state/started.pids" 2>/dev/null); do
  kill "$pid" 2>/dev/null || continue
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  kill -9 "$pid" 2>/dev/null || true
done
: > "$state/started.pids"
# The default-path link to this cluster's config, if start.sh made it (and it still points here).
if [ -f "$state/linked.files" ]; then
  while read -r link; do
    [ "$(readlink "$link")" = "$state/slurm.conf" ] && rm -f "$link"
  done < "$state/linked.files"
  rm -f "$state/linked.files"
fi
