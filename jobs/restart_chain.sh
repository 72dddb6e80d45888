#!/usr/bin/env bash
# Submits a chain of N jobs of jobs/wetcd.sbatch (default 3), each waiting for the one before
# (--dependency=afterany:JOBID): the first runs the scene, every later one restarts from the
# newest checkpoint in the output directory, whatever way the one before ended. Prints the job
# ids, one a line, first to last.
#
#   WETCD_SCENE=input/deposition.yaml WETCD_OUTPUT=out/dep jobs/restart_chain.sh 4 --time=12:00:00
#
# Arguments: N, then options passed to every sbatch (they override the #SBATCH lines).
# Environment: that of wetcd.sbatch (WETCD_SCENE, WETCD_OUTPUT, WETCD_EXE, WETCD_ARGS,
# MPIRUN_FLAGS), passed on by sbatch; WETCD_SBATCH names another batch script.
# A link that starts after the scene is done restarts from the last checkpoint, has no step
# left to run and exits 0 at once; cancel the rest with `scancel JOBID...` if you like.
set -euo pipefail

links=${1:-3}
[ $# -gt 0 ] && shift
if ! [[ "$links" =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: $0 [N] [sbatch options...]  (N: number of jobs, default 3)" >&2
  exit 1
fi
: "${WETCD_SCENE:?set WETCD_SCENE to the scene file}"
: "${WETCD_OUTPUT:?set WETCD_OUTPUT to the output directory}"
script=${WETCD_SBATCH:-$(dirname "$0")/wetcd.sbatch}

previous=""
for ((i = 1; i <= links; i++)); do
  dependency=()
  [ -n "$previous" ] && dependency=(--dependency="afterany:$previous")
  # --parsable prints "JOBID" or "JOBID;CLUSTER"
  id=$(sbatch --parsable "${dependency[@]}" "$@" "$script")
  id=${id%%;*}
  echo "$id"
  previous=$id
done
