/* Topology of the body-joint graph (ground is a vertex): spanning tree over
 * the joints that place a body (all but distance links), loop-closure joints,
 * and loop blocks (biconnected components that contain a cycle). */
#ifndef KANESIM_TOPOLOGY_H
#define KANESIM_TOPOLOGY_H

#include "kanesim/model.h"

/* Fill body_tree_joint, body_tree_parent, tree_order, ntree, tree_width,
 * joint_in_tree, joint_reversed, joint_block, nblock (arrays already
 * allocated in m; joint_nrow filled: the width counts rows). */
int ks_topology_build(ks_model *m, ks_error *err);

#endif
