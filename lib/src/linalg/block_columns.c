/* Local speed columns of a loop block. */
#include "linalg/block_columns.h"

/* Number the bodies of the rows in order of first appearance. */
int ks_block_columns(const ks_model *m, const int *rows, int nr, int *col) {
  int n = 0;
  for (int i = 0; i < nr; i++) {
    int j = m->row_joint[rows[i]];
    int bs[2] = {m->joint_parent[j], m->joint_child[j]};
    for (int t = 0; t < 2; t++)
      if (bs[t] >= 0 && col[bs[t]] < 0) {
        col[bs[t]] = n;
        n += m->body_particle[bs[t]] ? 3 : 6;
      }
  }
  return n;
}

/* Set col back to -1 for the bodies of the rows. */
void ks_block_columns_clear(const ks_model *m, const int *rows, int nr, int *col) {
  for (int i = 0; i < nr; i++) {
    int j = m->row_joint[rows[i]];
    if (m->joint_parent[j] >= 0) col[m->joint_parent[j]] = -1;
    if (m->joint_child[j] >= 0) col[m->joint_child[j]] = -1;
  }
}
