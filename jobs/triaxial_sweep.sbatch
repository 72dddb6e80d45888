#!/usr/bin/env bash
# Triaxial compression of wet and dry samples (chapter Sec. 4.4, Fig. 19): input/triaxial.yaml at
# the confining stresses sigma3 = 20, 40, 60 and the liquid contents Wc = 0, 1, 3, 6, 10, 15, 20,
# 30, 40 %, one Slurm array task per pair (27 tasks), one output directory each:
# OUT/s${sigma3}_w${Wc in %}. Task k runs sigma3 = SIGMAS[k / 9] and Wc = WCS[k % 9]
# (k = 0..8: sigma3 = 20, k = 9..17: 40, k = 18..26: 60).
#
#   sbatch jobs/triaxial_sweep.sbatch              all 27 tasks as a job array
#   sbatch --array=0-8 jobs/triaxial_sweep.sbatch  only sigma3 = 20
#   bash jobs/triaxial_sweep.sbatch                all tasks one after the other (on this machine)
#   TASK=4 bash jobs/triaxial_sweep.sbatch         one task (here sigma3 = 20, Wc = 10 %)
#   .venv/bin/python -m wetcd_post triaxial out/triaxial_sweep/s*_w*
#         the peak states, the Mohr-Coulomb envelope tau = tan(phi) sigma + c per Wc and its
#         errors (a table), Fig. 19 a, b (triaxial_curves.png), 19 c (triaxial_envelope.png),
#         c and phi against Wc (triaxial_parameters.png) in out/triaxial_sweep (docs/TRIAXIAL.md)
#
# Every wall holds the hydrostatic stress sigma3 while the sample is prepared; the scene's
# compression phase then turns bottom into a fixed wall and top into a strain-rate wall and keeps
# the lateral walls' (x0, x1, y0, y1) stress. Wet tasks up to the pendular model's limit
# (Wc <= 2.4 %, above it bridges merge into clusters) set liquid.model=pendular and liquid.content
# (a fraction): the liquid is on the grains from the start. Wetter tasks use the funicular model
# (docs/FUNICULAR.md) as input/triaxial_funicular.yaml does: bridges at Wc = 0.2 % from the start
# (liquid.content=0.002, between grains closer than liquid.bridge_gap=0.05), then, in the phase
# 'friction' (mu = 0.3 under the six stress walls), condensation up to the task's Wc
# (liquid.source.until_content) at 0.06 % of the void per step (the rate of the 500-grain run: the
# liquid volume per time is that share of the void estimated at solid fraction 0.6), the phase
# lengthened to the steps this takes plus 50, then the compression as for every task.
#
# A task whose directory already holds checkpoints restarts from the newest one (by step
# number), so a requeued or resubmitted task continues its run.
#
# Environment: WETCD (default build/wetcd of this source tree), OUT (default out/triaxial_sweep),
# GRAIN_VOLUME (the grains' volume, default 21617, that of input/triaxial.yaml's 5000 grains),
# SCENE (default input/triaxial.yaml of this source tree), RANKS (MPI ranks, default
# SLURM_NTASKS or 1; with RANKS > 1 the run goes through `$MPIRUN -n $RANKS`, MPIRUN default
# mpirun), TASK (one task, without Slurm).
#
#SBATCH --job-name=wetcd-triaxial-sweep
#SBATCH --array=0-26
#SBATCH --ntasks=1
#SBATCH --time=24:00:00
#SBATCH --output=%x-%A_%a.out

set -euo pipefail
here=$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")
[ -n "${SLURM_SUBMIT_DIR:-}" ] && here="$SLURM_SUBMIT_DIR/jobs"
root=$(dirname "$here")
wetcd=${WETCD:-$root/build/wetcd}
out=${OUT:-out/triaxial_sweep}
scene=${SCENE:-$root/input/triaxial.yaml}
ranks=${RANKS:-${SLURM_NTASKS:-1}}
mpirun=${MPIRUN:-mpirun}
SIGMAS=(20 40 60)
WCS=(0 1 3 6 10 15 20 30 40)   # in %
PENDULAR_MAX=2.4               # %: the largest content the pendular model holds
GRAIN_VOLUME=${GRAIN_VOLUME:-21617}  # the grains' volume of the scene (funicular tasks' rate)
WC_PER_STEP=0.0006             # funicular tasks: condensation per step, a share of the void
ntasks=$(( ${#SIGMAS[@]} * ${#WCS[@]} ))

# The newest checkpoint of a directory, by step number (the part of the name between
# "checkpoint_" and ".h5"); empty if none.
newest_checkpoint() {
  [ -d "$1" ] || return 0   # a task's first run: nothing to continue (and find would fail)
  find "$1" -maxdepth 1 -name 'checkpoint_*.h5' 2>/dev/null |
    sed -n 's|^\(.*/checkpoint_\([0-9][0-9]*\)\.h5\)$|\2 \1|p' | sort -n | tail -n 1 | cut -d' ' -f2-
}

run_task() {
  local k=$1
  if ! [[ "$k" =~ ^[0-9]+$ ]] || [ "$k" -ge "$ntasks" ]; then
    echo "triaxial_sweep: task '$k' out of range (0..$((ntasks - 1)))" >&2
    return 2
  fi
  local sigma=${SIGMAS[$((k / ${#WCS[@]}))]} wc=${WCS[$((k % ${#WCS[@]}))]}
  local dir="$out/s${sigma}_w${wc}"
  local args=(run "$scene" --output "$dir")
  local w
  for w in x0 x1 y0 y1 bottom top; do
    args+=(--set "walls.$w.stress=$sigma")
  done
  local content
  content=$(awk -v w="$wc" 'BEGIN { printf "%.12g", w / 100 }')
  if awk -v w="$wc" -v m="$PENDULAR_MAX" 'BEGIN { exit !(w > m) }'; then
    # The condensation's rate and the phase's length (above); the void at solid fraction 0.6 of
    # the grains' volume (their mass at density 1, 21617 for the 5000 grains of input/triaxial.yaml).
    local rate steps
    rate=$(awk -v v="$GRAIN_VOLUME" -v s="$WC_PER_STEP" -v dt="$DT" 'BEGIN { printf "%.12g", v / 0.6 * 0.4 * s / dt }')
    steps=$(awk -v w="$content" -v s="$WC_PER_STEP" 'BEGIN { n = (w - 0.002) / s; printf "%d", (n == int(n) ? n : int(n) + 1) + 50 }')
    args+=(--set liquid.model=funicular --set liquid.content=0.002 --set liquid.bridge_gap=0.05
           --set "protocol.friction.set={contact.friction: 0.3, liquid.source.kind: condensation, liquid.source.rate: $rate, liquid.source.until_content: $content}"
           --set "protocol.friction.until={steps: $steps}")
  elif awk -v w="$wc" 'BEGIN { exit !(w > 0) }'; then
    args+=(--set liquid.model=pendular --set "liquid.content=$content")
  fi
  local restart
  restart=$(newest_checkpoint "$dir")
  if [ -n "$restart" ]; then
    args+=(--restart "$restart")
    echo "triaxial_sweep: task $k: restarting from $restart"
  fi
  mkdir -p "$out"
  local cmd=("$wetcd" "${args[@]}")
  [ "$ranks" -gt 1 ] && cmd=("$mpirun" -n "$ranks" "${cmd[@]}")
  echo "triaxial_sweep: task $k (sigma3 = $sigma, Wc = $wc %): ${cmd[*]}"
  "${cmd[@]}"
}

if ! [ -f "$scene" ]; then
  echo "triaxial_sweep: scene not found: $scene (set SCENE)" >&2
  exit 2
fi
# The scene's time step, as `wetcd check` resolves it (the funicular tasks' condensation rate is a
# share of the void per step).
DT=$("$wetcd" check "$scene" | sed -n 's/^time: {dt: \([^,}]*\).*/\1/p')
if ! [[ "$DT" =~ ^[0-9.eE+-]+$ ]]; then
  echo "triaxial_sweep: could not read time.dt of $scene from '$wetcd check'" >&2
  exit 2
fi
task=${SLURM_ARRAY_TASK_ID:-${TASK:-}}
if [ -n "$task" ]; then
  run_task "$task"
  exit $?
fi
failed=()
for ((k = 0; k < ntasks; k++)); do
  run_task "$k" || failed+=("$k")
done
if [ "${#failed[@]}" -gt 0 ]; then
  echo "triaxial_sweep: failed tasks: ${failed[*]}" >&2
  exit 1
fi
