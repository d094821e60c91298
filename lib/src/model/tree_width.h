/* Elimination width of the spanning forest: the most loop-closure rows open at
 * once when the closures are eliminated in a tip-to-base sweep of the tree,
 * the quantity whose cube the joint path's loop elimination pays per node. */
#ifndef KANESIM_TREE_WIDTH_H
#define KANESIM_TREE_WIDTH_H

#include "kanesim/model.h"

/* Width of the tree in m (body_tree_parent, tree_order, joint_in_tree), each
 * closure weighted by joint_nrow, into *width. The sweep: bodies in reverse
 * tree_order, then a virtual root (the ground) whose children are the tree
 * roots in tree_order. At a node the live set starts with the closures ending
 * there; each child in tree_order adds its frontier (the closures it passes
 * up), then the closures with both ends merged (the node and the children so
 * far; a ground end only at the virtual root) leave. The width is the largest
 * live set, measured after each start and each addition (before the leaving).
 * Returns 0 or KS_ERR_MEMORY; O((nbody + njoint) log nbody). */
int ks_tree_width(const ks_model *m, int *width);

#endif
