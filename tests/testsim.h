/* Helpers of the tests that compare the formulations column by column and
 * reach into ks_sim (sim_internal.h): output-column groups, and putting the
 * maximal path at a given state. Header-only, static functions. */
#ifndef KANESIM_TESTSIM_H
#define KANESIM_TESTSIM_H

#include <string.h>

#include "sim/sim_internal.h"
#include "testutil.h"

/* Column group of an output column name: 0 q, 1 u, 2 a, 3 x, 4 F, 5 M. */
TU_FN int tu_column_group(const char *name) {
  const char *s = strrchr(name, '.');
  s = s ? s + 1 : name;
  switch (s[0]) {
    case 'q': return 0;
    case 'u': return 1;
    case 'a': return 2;
    case 'F': return 4;
    case 'M': return 5;
    default: return 3;
  }
}

/* Names of the groups of tu_column_group. */
static const char *const tu_group_name[6] = {"q", "u", "a", "x", "F", "M"};

/* Put the maximal engine at time t and maximal state (q, v) (its output row is
 * then computed there, from its own acceleration-level system). */
TU_FN void tu_sim_set_state(ks_sim *s, double t, const double *q, const double *v) {
  double *y = N_VGetArrayPointer(s->me->drv->yout);
  memcpy(y, q, sizeof(double) * (size_t)s->m->nq);
  memcpy(y + s->eng.off_v, v, sizeof(double) * (size_t)s->m->nv);
  s->t = t;
}

/* The output row (ks_sim's columns) of a joint engine run on its own (model m,
 * reactions as in its options): its frame, made into a row by output.c. */
TU_FN int tu_joint_engine_row(ks_joint_engine *je, const ks_model *m, int reactions, double *row, ks_error *err) {
  ks_output_frame f;
  if (ks_output_frame_init(&f, m, reactions)) return KS_ERR_MEMORY;
  int rc = ks_joint_engine_output_frame(je, &f, err);
  if (!rc) ks_output_frame_row(m, reactions, &f, row);
  ks_output_frame_free(&f);
  return rc;
}

#endif
