/* The cases of a sweep on disk: DIR/sweep.json (what made them), DIR/cases.txt
 * (their names, one a line: parallel's input), and per case DIR/cases/NNNN/
 * with case.json (scene, options, outputs, the varied values), scene.json
 * where the scene itself varies, and what running it leaves: result.json
 * (status, error, stats, outputs, elapsed time, peak memory), out.csv,
 * run.err, check.txt. */
#ifndef KANESIM_APPS_SWEEP_CASE_H
#define KANESIM_APPS_SWEEP_CASE_H

#include <stddef.h>

#include "sweep_spec.h"

/* Digits of the case names (at least 4). */
int sw_case_width(long ncase);

/* DIR/cases/NNNN of case k in buf; 0, or 1 after an error line. */
int sw_case_dir(const sw_spec *sp, long k, char *buf, size_t bufsize);

/* Write every case of sp into sp->dir. fresh: a new sweep (earlier results and
 * parallel's joblog removed); else (--resume) DIR must hold this spec's sweep
 * (DIR/sweep.json), and results stay. Returns 0, or 1 after one error line. */
int sw_cases_write(const sw_spec *sp, int fresh);

/* 0 if DIR/sweep.json records this spec (its hash), else 1 after one error line. */
int sw_cases_check(const sw_spec *sp);

/* Run the case in casedir (`kanesim sweep --run-case CASEDIR`, what parallel
 * and the SLURM array call): `kanesim run SCENE ARGS --stats --no-progress
 * -o out.csv`, then `kanesim check SCENE` when an output needs it, and its
 * result.json. Returns 0 when the case ran, 1 when it failed (result.json
 * says why; one line "error: sweep: case NNNN failed: ..." on stderr), 2 when
 * result.json could not be written. */
int sw_case_run(const char *casedir);

#endif
