/* When the loop blocks' rank and load computations take the dense PUTD
 * kernel (O(n m²) for m rows over n columns) and when a sparse one: one table
 * for every engine, by how often the computation runs. Sizes are entries
 * (columns x rows) of the block matrix.
 *
 *   one-time rank decisions (the 3-D compile, assembly.c; planar mode's
 *   rows, planar_engine.c): above KS_DENSE_ONCE_LIMIT, sparse QR
 *   (block_rank.h); KS_RANK_DENSE_LIMIT (tuning.h) overrides it for tests;
 *
 *   per-step re-decisions (the 3-D rank monitor, rank_monitor.c): above
 *   KS_DENSE_STEP_LIMIT, the sparse Gram factor (rank_gram.h);
 *
 *   minimum-norm loads at output rows (maximal_output.c), which have no
 *   sparse kernel: above KS_DENSE_MINNORM_LIMIT the dependent rows' loads
 *   stay zero (determinate components are unaffected). */
#ifndef KANESIM_DENSE_LIMITS_H
#define KANESIM_DENSE_LIMITS_H

/* A one-time dense decision at this size is a few ms (200 x 200: 8e6 flops);
 * sparse QR is faster from there on a ladder (500 loops: 0.36 s against the
 * dense kernel's 7.9 s, block_rank.h). */
#define KS_DENSE_ONCE_LIMIT 40000.0

/* The per-step check: the Gram factor was faster from 480 entries up (CPU of
 * a 3-D run, rtol 1e-8, dense -> sparse: four_bar 0.074 -> 0.067 s, Bricard
 * 0.31 -> 0.11 s, gen fourbars --n 8 1.54 -> 0.53 s; the rhombic linkage
 * (360 entries) 0.042 -> 0.040 s), with the same decisions. */
#define KS_DENSE_STEP_LIMIT 400.0

/* 4e6 doubles = 32 MB for the block and as much for the PUTD workspace, at
 * each output row. */
#define KS_DENSE_MINNORM_LIMIT 4e6

#endif
