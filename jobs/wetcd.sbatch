#!/usr/bin/env bash
# One Slurm job running one wetcd scene; the same script serves every link of a restart chain
# (jobs/restart_chain.sh): when the output directory already holds checkpoints, the run restarts
# from the newest one. README.md, section "Batch jobs (Slurm)", explains each line.
#
#   WETCD_SCENE=input/deposition.yaml WETCD_OUTPUT=out/dep sbatch jobs/wetcd.sbatch
#
# Environment (sbatch passes the submitting shell's environment to the job):
#   WETCD_SCENE   scene file (required)
#   WETCD_OUTPUT  output directory (required)
#   WETCD_EXE     wetcd executable (default build/wetcd; relative paths are relative to the
#                 directory the job was submitted from)
#   WETCD_ARGS    extra arguments for `wetcd run`, split on blanks (e.g. "--set time.steps=4000")
#   MPIRUN_FLAGS  extra arguments for mpirun (e.g. "--allow-run-as-root --oversubscribe")
#
# Exit code: wetcd's (0 scene done, 1 bad input, 2 runtime failure, 3 stopped by a signal with a
# checkpoint written: the next link continues from it).
#
#SBATCH --job-name=wetcd
#SBATCH --ntasks=2
#SBATCH --time=24:00:00
#SBATCH --signal=B:USR1@120
#SBATCH --output=%x-%j.out

set -uo pipefail

: "${WETCD_SCENE:?set WETCD_SCENE to the scene file}"
: "${WETCD_OUTPUT:?set WETCD_OUTPUT to the output directory}"
exe=${WETCD_EXE:-build/wetcd}
ntasks=${SLURM_NTASKS:-2}

# Signals. USR1 (sent by Slurm, --signal=B:USR1@SECONDS, to this shell only) is passed on to
# mpirun, which forwards it to the ranks; wetcd then writes a checkpoint on all ranks and exits
# with code 3. wetcd catches it only once it has set up the run (read the scene or the
# checkpoint, distributed the grains), just after it writes OUTPUT/scene.resolved.yaml: a signal
# before that kills a rank without a checkpoint, and one before mpirun has started the ranks is
# lost. So a USR1 is held until that file is newer than the launch of mpirun; one that comes
# before mpirun is launched stops the job at once with exit code 3 (nothing run, nothing lost).
# TERM (scancel, the time limit) is not passed on: Slurm sends it to every process of the job,
# mpirun forwards it too, and wetcd checkpoints; another signal to mpirun at that moment makes it
# kill the ranks before they have. mpirun then exits with 1 whatever the ranks did, so after a
# TERM the script reports 3 where this job wrote a checkpoint.
pid=""
interrupted=""
terminated=""
launched=$(mktemp)
trap 'rm -f "$launched"' EXIT
# shellcheck disable=SC2317  # called by the traps below
forward() {
  interrupted=1
  if [ -z "$pid" ]; then
    echo "wetcd.sbatch: $(date +%T) got SIG$1 before wetcd was started; wetcd exit code 3"
    exit 3
  fi
  if [ "$1" = TERM ]; then
    terminated=1
    echo "wetcd.sbatch: $(date +%T) got SIGTERM (scancel or the time limit); waiting for wetcd"
    return
  fi
  if ! [ "$WETCD_OUTPUT/scene.resolved.yaml" -nt "$launched" ]; then
    echo "wetcd.sbatch: $(date +%T) got SIG$1 while wetcd is starting; holding it"
    while ! [ "$WETCD_OUTPUT/scene.resolved.yaml" -nt "$launched" ] && kill -0 "$pid" 2>/dev/null; do
      sleep 0.2
    done
    sleep 1
  fi
  echo "wetcd.sbatch: $(date +%T) got SIG$1, sending it to mpirun (pid $pid)"
  kill -"$1" "$pid" 2>/dev/null
}
trap 'forward USR1' USR1
trap 'forward TERM' TERM

# The newest checkpoint, by step number (the part of the name between "checkpoint_" and ".h5").
restart=()
newest=$(find "$WETCD_OUTPUT" -maxdepth 1 -name 'checkpoint_*.h5' 2>/dev/null |
         sed -n 's|^\(.*/checkpoint_\([0-9][0-9]*\)\.h5\)$|\2 \1|p' | sort -n | tail -n 1 | cut -d' ' -f2-)
if [ -n "$newest" ]; then
  restart=(--restart "$newest")
  echo "wetcd.sbatch: restarting from $newest"
fi

# shellcheck disable=SC2206  # MPIRUN_FLAGS and WETCD_ARGS are meant to be split on blanks
cmd=(mpirun ${MPIRUN_FLAGS:-} -n "$ntasks" "$exe" run "$WETCD_SCENE" --output "$WETCD_OUTPUT"
     "${restart[@]}" ${WETCD_ARGS:-})
echo "wetcd.sbatch: $(date +%T) job ${SLURM_JOB_ID:-?} on ${SLURM_JOB_NODELIST:-$(hostname)}: ${cmd[*]}"
touch "$launched"
"${cmd[@]}" &
pid=$!

# `wait` returns early (status > 128) when a trapped signal arrives: then wait again; bash keeps
# the status of an exited background job, so the second wait returns it even if mpirun is gone.
while :; do
  interrupted=""
  wait "$pid"
  rc=$?
  [ -z "$interrupted" ] && break
done
if [ -n "$terminated" ] && [ "$rc" -ne 0 ] &&
   [ -n "$(find "$WETCD_OUTPUT" -maxdepth 1 -name 'checkpoint_*.h5' -newer "$launched" 2>/dev/null)" ]; then
  echo "wetcd.sbatch: mpirun exit code $rc after SIGTERM, and this job wrote a checkpoint"
  rc=3
fi
echo "wetcd.sbatch: $(date +%T) wetcd exit code $rc"
exit "$rc"
