#!/usr/bin/env bash
# A platoon sweep on a Slurm cluster: 64 ranks of one thread each; rank 0 writes the CSV
# journal. Close to the time limit Slurm signals this script, which stops the sweep between
# points and requeues the job; the requeued job runs the same command, whose --resume keeps
# every finished row (a fresh file is simply started). Should the job be killed outright, no
# finished row is lost either: submit it again. Submit with: sbatch examples/slurm/sweep.sbatch
#SBATCH --job-name=platoon-sweep
#SBATCH --ntasks=64
#SBATCH --cpus-per-task=1
#SBATCH --time=04:00:00
#SBATCH --signal=B:USR1@300
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=platoon-sweep-%j.log

platoon=${PLATOON:-platoon}
out=${OUT:-$SLURM_SUBMIT_DIR/friction_gx_gv_rho.csv}

stop_and_requeue() {
  echo "time limit near: stopping the sweep, then requeueing job $SLURM_JOB_ID"
  # srun hands SIGTERM to every rank: rank 0 starts no further point, the points under way
  # are finished and written, and the job exits 130.
  kill -TERM "$sweep" 2>/dev/null
  wait "$sweep"
  scontrol requeue "$SLURM_JOB_ID"
  exit 0
}
trap stop_and_requeue USR1

# The 4-D study of 30^4 = 810,000 points. With Open MPI's mpirun instead of srun (Slurm
# without PMIx): mpirun "$platoon" sweep --mpi ... (mpirun reads the allocation).
srun "$platoon" sweep --mpi --threads "${SLURM_CPUS_PER_TASK:-1}" \
  --param friction --values 1.4:2.8:30 --param gx --values 0.5:2:30 \
  --param gv --values 0.5:2:30 --param rho_v --values 0.3:0.45:30 --n 1200 \
  --metrics total_abs_error,half_period,stable,status --out "$out" --resume --json &
sweep=$!
wait "$sweep"
