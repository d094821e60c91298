/* Experiment knobs from the environment (tuning.h): the library's only getenv. */
#include "base/tuning.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


/* A double knob: the variable's value when set (even empty: atof), else def. */
static double env_double(const char *name, double def) {
  const char *v = getenv(name);
  return v ? atof(v) : def;
}

/* An int knob, as env_double. */
static int env_int(const char *name, int def) {
  const char *v = getenv(name);
  return v ? atoi(v) : def;
}

/* A switch forced by a non-empty variable (1 / 0), else -1. */
static int env_force(const char *name) {
  const char *v = getenv(name);
  return v && *v ? atoi(v) != 0 : -1;
}

/* The knobs now. */
ks_tuning ks_tuning_from_env(void) {
  ks_tuning t;
  memset(&t, 0, sizeof t);
  t.fd_jacobian = env_int("KS_FD_JACOBIAN", 0);
  t.atol_lam = env_double("KS_ATOL_LAM", NAN);
  t.atol_mu = env_double("KS_ATOL_MU", 1e6);
  t.h_lam = env_double("KS_H_LAM", 1e-6);
  t.nlconv = env_double("KS_NLCONV", NAN);
  t.dcj = env_double("KS_DCJ", NAN);
  t.noscale = getenv("KS_NOSCALE") != NULL;
  t.ida_test = getenv("KS_IDA_TEST") != NULL;
  t.ss_floor = env_double("KS_SS_FLOOR", 0.1);
  t.tau_off = env_double("KS_TAU_OFF", 5e-2);
  t.tau_on = env_double("KS_TAU_ON", 6e-2);
  t.rank_hold = env_int("KS_RANK_HOLD", 30);
  t.rank_dense_limit = env_double("KS_RANK_DENSE_LIMIT", NAN);
  t.klu_initmem = env_double("KS_KLU_INITMEM", 3.0);
  const char *lim = getenv("KS_KLU_INT32_LIMIT");
  t.klu_int32_limit = lim && *lim ? atoll(lim) : (int64_t)INT32_MAX - 1;
  t.split = env_force("KS_SPLIT");
  t.omp_vectors = env_force("KS_OMP_VECTORS");
  const char *mode = getenv("KS_JOINT_NEWTON");
  t.joint_newton = !mode ? -1 : !strcmp(mode, "dense") ? 2 : !strcmp(mode, "every") ? 1 : 0;
  t.joint_refresh = env_int("KS_JOINT_REFRESH", 1);
  t.joint_atol_lam = env_double("KS_JOINT_ATOL_LAM", 1.0);
  t.joint_noise_k = env_double("KS_JOINT_NOISE_K", 100.0);
  t.joint_rho_lam = env_double("KS_JOINT_RHO_LAM", 2.5e-3);
  const char *sp = getenv("KS_JOINT_SPRINGS");
  t.joint_springs = !(sp && !atoi(sp));
  const char *hf = getenv("KS_JOINT_HFULL");
  t.joint_hfull = hf && atoi(hf);
  const char *drop = getenv("KS_JOINT_DENSE_DROP");
  if (drop) snprintf(t.joint_dense_drop, sizeof t.joint_dense_drop, "%s", drop);
  t.joint_planar = env_int("KS_JOINT_PLANAR", 1) != 0;
  t.erk_table = env_int("KS_ERK_TABLE", -1);
  t.erk_adapt = env_int("KS_ERK_ADAPT", -1);
  return t;
}
