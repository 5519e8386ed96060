#!/bin/bash
# A parameter sweep on a Slurm cluster: one MPI job, one communicator per grid point.
#
# `fenics-rods study` (a grid over scene keys) and `fenics-rods batch` (a list of scene files)
# split MPI.COMM_WORLD: each point or scene is solved whole on one rank with MPI.COMM_SELF
# (the serial solvers: each result is that point's serial run) and rank 0 writes the one
# table (study.csv/md/png, or batch.csv/md). A 1,000-point sweep on 64 ranks runs 16 points
# per rank, the largest first. No scheduler of our own: MPI is the engine, Slurm the queue.
#
# Submit:  sbatch docker/slurm_sweep.sh
# Set up once (on a login node, in the repository): bash scripts/setup.sh
#
#SBATCH --job-name=fenics-rods-sweep
#SBATCH --ntasks=64
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=sweep-%j.log
set -euo pipefail

export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1  # one core per rank
source .venv/bin/activate

# 1. A grid: 10 stiffnesses x 10 meshes x 10 load steppings = 1,000 runs of one scene.
srun fenics-rods study demos/elastica.toml \
    --vary rod.stiffness.EA=1e2,1e3,1e4,1e5,1e6,1e7,1e8,1e9,1e10,1e11 \
    --vary elements=8,12,16,24,32,48,64,96,128,192 \
    --vary load_steps=1,2,3,4,5,6,7,8,9,10 \
    --out "results/study-$SLURM_JOB_ID"

# 2. Or a list of scene files written by any script (one folder per scene, one table):
#    srun fenics-rods batch scenes/*.toml --out "results/batch-$SLURM_JOB_ID"
