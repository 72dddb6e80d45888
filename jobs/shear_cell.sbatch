#!/usr/bin/env bash
# The plane shear cell of the chapter's Sec. 4.1 (input/shear_cell.yaml) at its two cohesion
# numbers, one after the other, through jobs/wetcd.sbatch (which restarts from the newest
# checkpoint when its output directory has one, so resubmitting this job continues both runs):
#
#   sbatch jobs/shear_cell.sbatch
#
# eta_coh = 2 pi R gamma / (P R^2) with R ~ 1, gamma = 1:
#   out/shear_cell_confined   P = 125  (eta_coh ~ 0.05: near-linear shear, diffusive spreading)
#   out/shear_cell_cohesive   P = 0.6  (eta_coh ~ 10: the wet zone moves as a plug)
# Then, for each directory:
#   .venv/bin/python -m wetcd_post liquid DIR            liquid and v_x profiles over height (PNG)
#   .venv/bin/python -m wetcd_post diffusion DIR --wall lid   fitted D in R^2 per unit shear strain
#
#SBATCH --job-name=wetcd-shear-cell
#SBATCH --ntasks=2
#SBATCH --time=24:00:00
#SBATCH --signal=B:USR1@120
#SBATCH --output=%x-%j.out

set -uo pipefail
here=$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")
[ -n "${SLURM_SUBMIT_DIR:-}" ] && here="$SLURM_SUBMIT_DIR/jobs"
export WETCD_SCENE=input/shear_cell.yaml
WETCD_OUTPUT=out/shear_cell_confined WETCD_ARGS="" bash "$here/wetcd.sbatch" || exit $?
WETCD_OUTPUT=out/shear_cell_cohesive WETCD_ARGS="--set walls.1.stress=0.6" bash "$here/wetcd.sbatch"
