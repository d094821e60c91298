/* Output frames (output_frame.h). */
#include "model/output_frame.h"

#include <stdlib.h>
#include <string.h>

/* Allocate. */
int ks_output_frame_init(ks_output_frame *f, const ks_model *m, int loads) {
  memset(f, 0, sizeof *f);
  size_t nj = (size_t)m->njoint + 1;
  f->joint_q = calloc(7 * nj, sizeof(double));
  f->joint_u = calloc(6 * nj, sizeof(double));
  f->joint_a = calloc(6 * nj, sizeof(double));
  f->body_x = calloc(3 * ((size_t)m->nbody + 1), sizeof(double));
  if (loads) f->load = calloc(6 * nj, sizeof(double));
  if (!f->joint_q || !f->joint_u || !f->joint_a || !f->body_x || (loads && !f->load)) {
    ks_output_frame_free(f);
    return KS_ERR_MEMORY;
  }
  return 0;
}

/* Free. */
void ks_output_frame_free(ks_output_frame *f) {
  free(f->joint_q);
  free(f->joint_u);
  free(f->joint_a);
  free(f->body_x);
  free(f->load);
  memset(f, 0, sizeof *f);
}
