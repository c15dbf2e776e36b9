#!/usr/bin/env bash
# Stops the daemons that tests/slurm/start.sh DIR started, by the process ids
# it recorded in DIR/slurmd.pid and DIR/slurmctld.pid (never by name).
set -uo pipefail

dir=${1:?usage: tests/slurm/stop.sh DIR}
for d in slurmd slurmctld; do
  f=$dir/$d.pid
  [ -f "$f" ] || continue
  pid=$(cat "$f")
  if kill -0 "$pid" 2>/dev/null; then
    kill -TERM "$pid"
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -KILL "$pid"
  fi
  rm -f "$f"
done
exit 0
