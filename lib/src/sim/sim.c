/* The simulation facade: chooses the engine and the integrator for a model
 * and options, creates the engine and its driver (ida_driver.h: BDF,
 * erk_driver.h: explicit Runge–Kutta), and reaches both through the engine
 * interface only (engine.h): time stepping, state, energies, statistics. */
#include "sim/sim_internal.h"

#include <stdlib.h>
#include <string.h>

#include <nvector/nvector_serial.h>

#include "base/spatial.h"
#include "base/tuning.h"
#include "engine/joint/joint_engine.h"
#include "engine/maximal/maximal_engine.h"
#include "engine/planar/planar_engine.h"
#include "model/planar.h"
#include "model/structure.h"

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

/* Create a simulation at the model's initial state. */
int ks_sim_create(const ks_model *m, const ks_sim_options *o, ks_sim **out, ks_error *err) {
  *out = NULL;
  ks_sim *s = calloc(1, sizeof *s);
  if (!s) return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  s->m = m;
  if (o) s->opt = *o; else ks_sim_options_default(&s->opt);
  int form = s->opt.formulation;
  if (form == KS_FORMULATION_AUTO && s->opt.integrator == KS_INTEGRATOR_ERK && m->joint_path) {
    form = KS_FORMULATION_JOINT; /* erk asked for: the path it runs on */
  } else if (form == KS_FORMULATION_AUTO) {
    char why[256];
    form = ks_formulation_choose(m, why, sizeof why);
  } else if (form == KS_FORMULATION_JOINT && !m->joint_path) { /* the compile's record (model/structure.h) */
    ks_sim_free(&s);
    return ks_error_set(err, KS_ERR_UNSUPPORTED, "%s: --formulation joint declines this scene: %s",
                        m->scene->source, m->joint_path_why);
  } else if (form == KS_FORMULATION_REDUCED) {
    char why[192];
    if (!ks_model_reduced_path(m, why, sizeof why)) {
      ks_sim_free(&s);
      return ks_error_set(err, KS_ERR_UNSUPPORTED, "%s: --formulation reduced declines this scene: %s",
                          m->scene->source, why);
    }
  }
  s->formulation = form;
  int integ = s->opt.integrator;
  if (integ == KS_INTEGRATOR_AUTO) {
    char why[512];
    ks_sim_options c = s->opt;
    c.formulation = form;
    integ = ks_integrator_choose(m, &c, why, sizeof why);
  } else if (integ == KS_INTEGRATOR_ERK && form != KS_FORMULATION_JOINT && form != KS_FORMULATION_REDUCED) {
    ks_sim_free(&s);
    return ks_error_set(err, KS_ERR_UNSUPPORTED, "%s: --integrator erk runs on the joint-coordinate path only, and "
                        "this run takes the maximal one (%s)", m->scene->source,
                        m->joint_path ? "--formulation maximal" : m->joint_path_why);
  }
  s->integrator = s->opt.integrator = integ;
  int rc = ks_maximal_init(&s->eng, m); /* also for energies and the loads of every path */
  if (!rc) rc = ks_sim_columns_init(s) ? KS_ERR_MEMORY : 0;
  if (rc) {
    ks_sim_free(&s);
    return ks_error_set(err, rc, "out of memory setting up the simulation");
  }
  ks_plane plane; /* planar scenes: three coordinates per body (planar_engine.h), the compile's plane */
  memcpy(plane.n, m->plane, sizeof plane.n);
  memcpy(plane.e1, m->plane + 3, sizeof plane.e1);
  memcpy(plane.e2, m->plane + 6, sizeof plane.e2);
  if (form == KS_FORMULATION_JOINT || form == KS_FORMULATION_REDUCED) {
    ks_sim_options jo = s->opt;
    jo.formulation = form; /* the joint engine eliminates the closures when reduced */
    rc = ks_joint_engine_create(m, &s->eng, &jo, &s->engine, err);
  }
  else if (!s->opt.no_planar && m->planar)
    rc = ks_planar_engine_create(m, &plane, &s->eng, &s->opt, &s->engine, err);
  else
    rc = ks_maximal_engine_create(m, &s->eng, &s->opt, &s->engine, err);
  if (!rc && integ == KS_INTEGRATOR_ERK)
    rc = ks_erk_driver_create(&s->engine, &s->opt, -1, 0, &s->erk, err);
  else if (!rc)
    rc = ks_ida_driver_create(&s->engine, &s->opt, &s->drv, err);
  if (rc) {
    ks_sim_free(&s);
    return rc;
  }
  s->yout = N_VGetArrayPointer(s->erk ? s->erk->yout : s->drv->yout);
  s->engine.ops->maximal_state(s->engine.data, s->yout, &s->q, &s->v);
  *out = s;
  return 0;
}

/* Integrate to tout: not before the current time, not past the stop time
 * (IDA and ERKStep stop there and their interpolant does not reach beyond). */
int ks_sim_advance(ks_sim *s, double tout, ks_error *err) {
  if (!(tout >= s->t))
    return ks_error_set(err, KS_ERR_ARGUMENT, "%s: cannot advance to t = %.17g: the simulation is at t = %.17g",
                        s->m->scene->source, tout, s->t);
  double stop = s->opt.t_stop;
  if (stop > 0 && tout > stop * (1 + 1e-12) + 1e-300)
    return ks_error_set(err, KS_ERR_ARGUMENT, "%s: cannot advance to t = %.17g past the stop time t_stop = %.17g",
                        s->m->scene->source, tout, stop);
  int rc = s->erk ? ks_erk_driver_advance(s->erk, tout, err) : ks_ida_driver_advance(s->drv, tout, err);
  s->t = s->erk ? s->erk->t : s->drv->t;
  s->engine.ops->maximal_state(s->engine.data, s->yout, &s->q, &s->v);
  return rc;
}

/* Current time. */
double ks_sim_time(const ks_sim *s) { return s->t; }

/* Maximal state at the current time. */
const double *ks_sim_q(const ks_sim *s) { return s->q; }
const double *ks_sim_v(const ks_sim *s) { return s->v; }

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

/* A body's mass-centre position and orientation. */
void ks_sim_body_pose(const ks_sim *s, int b, double x[3], double quat[4]) {
  const double *q = s->q + s->m->body_qadr[b];
  memcpy(x, q, 3 * sizeof(double));
  if (s->m->body_particle[b]) {
    quat[0] = 1, quat[1] = quat[2] = quat[3] = 0;
  } else {
    memcpy(quat, q + 3, 4 * sizeof(double));
  }
}

/* Kinetic and potential energy at the current state. */
void ks_sim_energy(ks_sim *s, double *kinetic, double *potential) {
  ks_maximal_energy(&s->eng, ks_sim_q(s), ks_sim_v(s), kinetic, potential);
}

/* Statistics so far. */
void ks_sim_get_stats(const ks_sim *s, ks_sim_stats *st) {
  if (s->erk)
    ks_erk_driver_stats(s->erk, st);
  else
    ks_ida_driver_stats(s->drv, st);
  st->formulation = s->formulation;
  st->integrator = s->integrator;
  st->t = s->t;
}

/* Evaluation timings of the engine in use. */
int ks_sim_time_evaluations(ks_sim *s, int reps, double *residual_s, double *newton_s) {
  if (s->drv)
    ks_ida_driver_time_evaluations(s->drv, reps, residual_s, newton_s);
  else
    *residual_s = *newton_s = -1;
  return 0;
}

/* The ordering option's name. */
const char *ks_ordering_option_name(int ordering) { return ordering < 0 ? "-" : ks_ordering_name(ordering); }

/* Free and set to NULL (the integrator before its engine, whose data its linear solver may use). */
void ks_sim_free(ks_sim **ps) {
  if (!ps || !*ps) return;
  ks_sim *s = *ps;
  ks_ida_driver_free(&s->drv);
  ks_erk_driver_free(&s->erk);
  if (s->engine.ops) s->engine.ops->destroy(s->engine.data);
  ks_maximal_free(&s->eng);
  if (s->colname)
    for (int i = 0; i < s->ncol; i++) free(s->colname[i]);
  free(s->colname);
  ks_output_frame_free(&s->frame);
  free(s);
  *ps = NULL;
}
