/* Output frames (output_frame.h). */
#include "model/output_frame.h"

#include <stdlib.h>
#include <string.h>

/* Allocate: one block of doubles, the arrays in it. */
int ks_output_frame_init(ks_output_frame *f, const ks_model *m, const ks_output_columns *c) {
  memset(f, 0, sizeof *f);
  size_t nj = (size_t)m->njoint, nb = (size_t)m->nbody;
  int loads = c->loads, poses = c->poses;
  double *p = calloc((7 + 6 + 6 + (loads ? 6 : 0)) * nj + (3 + (poses ? 4 : 0)) * nb + 1, sizeof(double));
  if (!p) return KS_ERR_MEMORY;
  f->joint_q = p;
  f->joint_u = f->joint_q + 7 * nj;
  f->joint_a = f->joint_u + 6 * nj;
  f->body_x = f->joint_a + 6 * nj;
  f->load = loads ? f->body_x + 3 * nb : NULL;
  f->body_q = poses ? f->body_x + 3 * nb + (loads ? 6 * nj : 0) : NULL;
  return 0;
}

/* Free. */
void ks_output_frame_free(ks_output_frame *f) {
  free(f->joint_q);
  memset(f, 0, sizeof *f);
}
