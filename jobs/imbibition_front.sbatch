#!/usr/bin/env bash
# The imbibition front of the chapter's Sec. 4.3 (input/imbibition_front.yaml) through
# jobs/wetcd.sbatch, which restarts from the newest checkpoint when out/imbibition_front has one
# (resubmitting continues the run). Measured: 15 min 52 s on one idle core of the 2-core test machine.
#
#   sbatch jobs/imbibition_front.sbatch
#   .venv/bin/python -m wetcd_post imbibition out/imbibition_front    front, profiles, Fig. 17 view
#   paraview out/imbibition_front/pores.xdmf                          the liquid body (state >= 1)
#
#SBATCH --job-name=wetcd-imbibition
#SBATCH --ntasks=1
#SBATCH --time=01:00:00
#SBATCH --signal=B:USR1@120
#SBATCH --output=%x-%j.out

set -uo pipefail
here=$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")
[ -n "${SLURM_SUBMIT_DIR:-}" ] && here="$SLURM_SUBMIT_DIR/jobs"
export WETCD_SCENE=input/imbibition_front.yaml
WETCD_OUTPUT=out/imbibition_front WETCD_ARGS="" bash "$here/wetcd.sbatch"
