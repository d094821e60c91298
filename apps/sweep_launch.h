/* Running the cases of a sweep: through GNU parallel on this machine's cores,
 * or as a SLURM job-array script for a cluster. */
#ifndef KANESIM_APPS_SWEEP_LAUNCH_H
#define KANESIM_APPS_SWEEP_LAUNCH_H

#include "sweep_spec.h"

/* Run every case with GNU parallel (`parallel --will-cite --joblog DIR/joblog`,
 * -j jobs: the spec's, else the cores; resume 1: `--resume`, the cases the
 * joblog lists as finished are skipped; 2: `--resume-failed`, only those that
 * succeeded are). Prints one line with the tally.
 * Returns 0 when every case ran, 1 after one error line. */
int sw_launch_parallel(const sw_spec *sp, long jobs, int resume);

/* Write DIR/sweep.sbatch, a job array of the cases (resume 1: those without a
 * result.json only; 2: those without an ok one), each task `kanesim sweep --run-case DIR/cases/NNNN`;
 * submit: run `sbatch` on it. Prints the script's path (and sbatch's job id).
 * Returns 0, or 1 after one error line. */
int sw_launch_slurm(const sw_spec *sp, int resume, int submit);

/* Cases of sp with a result.json: in *ok those that ran, in *failed those that failed. */
void sw_count_results(const sw_spec *sp, long *ok, long *failed);

#endif
