/* The structural facts a model's compile records once (ks_model's structure
 * fields): its loop-closure rows, whether it is planar and in which plane,
 * and whether the joint-coordinate engine can take it, each with the reason
 * when not. The formulation choice, the engines and `check` read them. */
#ifndef KANESIM_STRUCTURE_H
#define KANESIM_STRUCTURE_H

#include "kanesim/model.h"

/* Most entries of the joint path's dense closure Jacobian (closure rows x nv)
 * it accepts: 80 MB. */
#define KS_JOINT_MAX_DENSE 1e7

/* Whether row r is an active row of a joint outside the spanning tree. */
int ks_model_closure_row(const ks_model *m, int r);

/* Whether the reduced formulation (the joint engine with the loop closures
 * eliminated, joint_elim.h: no dense closure Jacobian) can simulate m; why not
 * into why. */
int ks_model_reduced_path(const ks_model *m, char *why, size_t nwhy);

/* The order of n rows (joint[i]: row i's joint) in which the loop elimination
 * takes them: tree rows leaves first, each closure's where its lowest common
 * ancestor's subtree is complete. The fixed order of the loop blocks' rank
 * decisions when COLAMD's would drop a tree row: only closure rows can then be
 * dependent (a tree joint's rows touch its parent body, which no earlier row
 * reaches but a sibling's), and the sparse QR's fill is the elimination's
 * (tree rows first in joint order filled R until a 1000-rung ladder on its comb
 * tree took 100 s to compile). malloc'd, NULL when out of memory. */
int *ks_tree_row_order(const ks_model *m, const int *joint, int n);

/* Record the structure fields of m (after its topology and initial state). */
void ks_model_record_structure(ks_model *m);

#endif
