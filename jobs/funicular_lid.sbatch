#!/usr/bin/env bash
# Funicular liquid on moving grains under a stress lid (issue 13, study 4): input/funicular_lid.yaml
# on 1 and on 2 ranks, each through jobs/wetcd.sbatch (which restarts from the newest checkpoint
# when the output directory has one, so resubmitting continues the runs). Then:
#
#   .venv/bin/python -m wetcd_post liquid-balance out/funicular_lid_1 out/funicular_lid_2
#
#SBATCH --job-name=wetcd-funicular-lid
#SBATCH --ntasks=2
#SBATCH --time=01:00:00
#SBATCH --signal=B:USR1@120
#SBATCH --output=%x-%j.out

set -uo pipefail
here=$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")
[ -n "${SLURM_SUBMIT_DIR:-}" ] && here="$SLURM_SUBMIT_DIR/jobs"
status=0
for ranks in 1 2; do
  SLURM_NTASKS=$ranks WETCD_SCENE=input/funicular_lid.yaml WETCD_OUTPUT=out/funicular_lid_$ranks WETCD_ARGS="" \
    bash "$here/wetcd.sbatch" || status=$?
done
exit $status
