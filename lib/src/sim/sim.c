/* The simulation facade: chooses the engine for a model and options, and
 * forwards time stepping, state, energies and statistics to it (the 3-D and
 * planar maximal engines run on the IDA driver, ida_driver.h). */
#include "sim/sim_internal.h"

#include <stdlib.h>
#include <string.h>

#include <nvector/nvector_serial.h>

#include "base/spatial.h"
#include "model/planar.h"
#include "base/tuning.h"

/* Default options. */
void ks_sim_options_default(ks_sim_options *o) {
  memset(o, 0, sizeof *o);
  o->rtol = 1e-6;
  o->atol = 1e-8;
  o->threads = 1;
  o->fd_jacobian = ks_tuning_from_env().fd_jacobian;
}

/* The ordering option's value of a name; -1 if unknown. */
int ks_ordering_parse_name(const char *name) { return ks_ordering_parse(name); }

/* The maximal-coordinate copy of the state (jq, jv) and the output columns of a
 * simulation that another engine (joint path, planar mode) integrates. */
static int engine_state_init(ks_sim *s, ks_error *err) {
  const ks_model *m = s->m;
  s->jq = malloc(sizeof(double) * ((size_t)m->nq + 1));
  s->jv = malloc(sizeof(double) * ((size_t)m->nv + 1));
  if (!s->jq || !s->jv) return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  return ks_sim_columns_init(s);
}

/* Create a simulation at the model's initial state. */
int ks_sim_create(const ks_model *m, const ks_sim_options *o, ks_sim **out, ks_error *err) {
  *out = NULL;
  ks_sim *s = calloc(1, sizeof *s);
  if (!s) return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  s->m = m;
  if (o) s->opt = *o; else ks_sim_options_default(&s->opt);
  int form = s->opt.formulation;
  if (form == KS_FORMULATION_AUTO) {
    char why[256];
    form = ks_formulation_choose(m, why, sizeof why);
  } else if (form == KS_FORMULATION_JOINT && !m->joint_path) { /* the compile's record (model/structure.h) */
    ks_sim_free(&s);
    return ks_error_set(err, KS_ERR_UNSUPPORTED, "%s: --formulation joint declines this scene: %s",
                        m->scene->source, m->joint_path_why);
  }
  s->st.formulation = form;
  int rc = ks_maximal_init(&s->eng, m); /* also for energies and the maximal state of the joint path */
  ks_plane plane; /* planar scenes: three coordinates per body (planar_engine.h), the compile's plane */
  memcpy(plane.n, m->plane, sizeof plane.n);
  memcpy(plane.e1, m->plane + 3, sizeof plane.e1);
  memcpy(plane.e2, m->plane + 6, sizeof plane.e2);
  int planar = !rc && form == KS_FORMULATION_MAXIMAL && !s->opt.no_planar && m->planar;
  if (!rc && (form == KS_FORMULATION_JOINT || planar)) { /* an engine with its own coordinates */
    rc = planar ? ks_planar_engine_create(m, &plane, &s->opt, &s->pe, err)
                : ks_joint_engine_create(m, &s->opt, &s->je, err);
    if (!rc) rc = engine_state_init(s, err);
    if (rc) {
      ks_sim_free(&s);
      return rc;
    }
    if (planar) ks_planar_engine_maximal_state(s->pe, s->jq, s->jv);
    else ks_joint_engine_maximal_state(s->je, s->jq, s->jv);
    *out = s;
    return 0;
  }
  if (!rc) rc = ks_sim_columns_init(s) ? KS_ERR_MEMORY : 0;
  if (rc) {
    ks_sim_free(&s);
    return ks_error_set(err, rc, "out of memory setting up the simulation");
  }
  rc = ks_maximal_engine_create(m, &s->eng, &s->opt, s->qprev, &s->me, err);
  if (rc) {
    ks_sim_free(&s);
    return rc;
  }
  *out = s;
  return 0;
}

/* Integrate to tout. */
int ks_sim_advance(ks_sim *s, double tout, ks_error *err) {
  if (s->je) {
    int rc = ks_joint_engine_advance(s->je, tout, err);
    s->t = ks_joint_engine_time(s->je);
    ks_joint_engine_maximal_state(s->je, s->jq, s->jv);
    return rc;
  }
  if (s->pe) {
    int rc = ks_planar_engine_advance(s->pe, tout, err);
    s->t = ks_planar_engine_time(s->pe);
    ks_planar_engine_maximal_state(s->pe, s->jq, s->jv);
    return rc;
  }
  int rc = ks_ida_driver_advance(s->me->drv, tout, err);
  if (!rc) s->t = s->me->drv->t;
  return rc;
}

/* Current time. */
double ks_sim_time(const ks_sim *s) { return s->t; }

/* Maximal state at the current time. */
const double *ks_sim_q(const ks_sim *s) { return s->me ? N_VGetArrayPointer(s->me->drv->yout) : s->jq; }
const double *ks_sim_v(const ks_sim *s) {
  return s->me ? N_VGetArrayPointer(s->me->drv->yout) + s->eng.off_v : s->jv;
}

/* A body-fixed point's world position. */
void ks_sim_body_point(const ks_sim *s, int b, const double offset[3], double x[3]) {
  const double *q = ks_sim_q(s) + s->m->body_qadr[b];
  double R[9], r[3] = {0, 0, 0};
  if (!s->m->body_particle[b]) {
    ks_quat_to_mat(R, q + 3);
    ks_mat3_mulvec(r, R, offset);
  }
  for (int k = 0; k < 3; k++) x[k] = q[k] + r[k];
}

/* Kinetic and potential energy at the current state. */
void ks_sim_energy(ks_sim *s, double *kinetic, double *potential) {
  ks_maximal_energy(&s->eng, ks_sim_q(s), ks_sim_v(s), kinetic, potential);
}

/* Statistics so far. */
void ks_sim_get_stats(const ks_sim *s, ks_sim_stats *st) {
  if (s->je) {
    ks_joint_engine_stats(s->je, st);
    st->formulation = KS_FORMULATION_JOINT;
    st->t = s->t;
    return;
  }
  if (s->pe) {
    ks_planar_engine_stats(s->pe, st);
    st->accel_solves += s->eng.nkkt; /* output rows: the planar system, and the 3-D one where it is still built (output.c) */
    st->planar = 1;
    st->t = s->t;
    return;
  }
  if (s->me) ks_ida_driver_stats(s->me->drv, st);
  else *st = s->st;
  st->t = s->t;
}

/* Evaluation timings of the engine in use. */
int ks_sim_time_evaluations(ks_sim *s, int reps, double *residual_s, double *newton_s) {
  ks_ida_driver *d = s->me ? s->me->drv : s->pe ? ks_planar_engine_driver(s->pe) : ks_joint_engine_driver(s->je);
  ks_ida_driver_time_evaluations(d, reps, residual_s, newton_s);
  return 0;
}

/* The ordering option's name. */
const char *ks_ordering_option_name(int ordering) { return ordering < 0 ? "-" : ks_ordering_name(ordering); }

/* Free and set to NULL. */
void ks_sim_free(ks_sim **ps) {
  if (!ps || !*ps) return;
  ks_sim *s = *ps;
  if (s->je) ks_joint_engine_free(&s->je);
  if (s->pe) ks_planar_engine_free(&s->pe);
  ks_maximal_engine_free(&s->me);
  free(s->jq);
  free(s->jv);
  ks_maximal_free(&s->eng);
  if (s->colname)
    for (int i = 0; i < s->ncol; i++) free(s->colname[i]);
  free(s->colname);
  free(s->qprev);
  free(s->vdot);
  free(s->lambda);
  free(s->lam_full);
  ks_output_frame_free(&s->frame);
  free(s);
  *ps = NULL;
}
