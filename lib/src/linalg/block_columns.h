/* Local speed columns of a loop block: the bodies its constraint rows touch,
 * numbered in order of first appearance (6 columns per rigid body, 3 per
 * particle). Shared by the rank decisions (assembly.c) and the minimum-norm
 * loads (output.c). */
#ifndef KANESIM_BLOCK_COLUMNS_H
#define KANESIM_BLOCK_COLUMNS_H

#include "kanesim/model.h"

/* Number the bodies of the full rows rows[0..nr): col[b] = first local column of
 * body b (col must be -1 for them on entry). Returns the number of columns. */
int ks_block_columns(const ks_model *m, const int *rows, int nr, int *col);

/* Set col back to -1 for the bodies of those rows. */
void ks_block_columns_clear(const ks_model *m, const int *rows, int nr, int *col);

#endif
