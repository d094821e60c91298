/* Experiment knobs from the environment (lib/src/tuning.c) against the
 * defaults and meanings in tuning.h's table: with every KS_* variable unset
 * the defaults (λ's atol NaN = rtol, IDA's own nlconv / dcj NaN, the split
 * and OpenMP vectors auto -1, ...); then each variable alone, with the whole
 * struct compared so that a variable changes its own field and no other:
 * KS_SPLIT / KS_OMP_VECTORS 0 / 1 / 2 / empty (auto), KS_JOINT_NEWTON dense /
 * every / anything else / unset, KS_KLU_INT32_LIMIT empty (default), the
 * switches, the numbers, a KS_JOINT_DENSE_DROP longer than its buffer. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "base/tuning.h"

extern char **environ;

/* Unset every KS_* variable (the whole environment, so none is missed). */
static void unset_ks(void) {
  for (int again = 1; again;) {
    again = 0;
    for (char **e = environ; *e; e++)
      if (!strncmp(*e, "KS_", 3)) {
        char name[256];
        size_t n = strcspn(*e, "=");
        snprintf(name, sizeof name, "%.*s", (int)n, *e);
        unsetenv(name);
        again = 1; /* environ changed under us: scan again */
        break;
      }
  }
}

/* The defaults of tuning.h's table. */
static ks_tuning defaults(void) {
  ks_tuning t;
  memset(&t, 0, sizeof t);
  t.fd_jacobian = 0;
  t.atol_lam = NAN;
  t.atol_mu = 1e6;
  t.h_lam = 1e-6;
  t.nlconv = NAN;
  t.dcj = NAN;
  t.noscale = 0;
  t.ida_test = 0;
  t.ss_floor = 0.1;
  t.tau_off = 5e-2;
  t.tau_on = 6e-2;
  t.rank_hold = 30;
  t.rank_dense_limit = NAN;
  t.klu_initmem = 3.0;
  t.klu_int32_limit = (int64_t)INT32_MAX - 1;
  t.split = -1;
  t.omp_vectors = -1;
  t.joint_newton = -1;
  t.joint_refresh = 1;
  t.joint_atol_lam = 1.0;
  t.joint_noise_k = 100.0;
  t.joint_rho_lam = 2.5e-3;
  t.joint_springs = 1;
  t.joint_hfull = 0;
  t.joint_planar = 1;
  return t;
}

/* Equal doubles, NaN equal to NaN. */
static int same(double a, double b) { return (isnan(a) && isnan(b)) || a == b; }

/* Every field of got against want; what names the case. */
static void compare(const char *what, const ks_tuning *g, const ks_tuning *w) {
#define CI(f) CHECK(g->f == w->f, "%s: " #f " = %lld, expected %lld", what, (long long)g->f, (long long)w->f)
#define CD(f) CHECK(same(g->f, w->f), "%s: " #f " = %.17g, expected %.17g", what, g->f, w->f)
  CI(fd_jacobian);
  CD(atol_lam);
  CD(atol_mu);
  CD(h_lam);
  CD(nlconv);
  CD(dcj);
  CI(noscale);
  CI(ida_test);
  CD(ss_floor);
  CD(tau_off);
  CD(tau_on);
  CI(rank_hold);
  CD(rank_dense_limit);
  CD(klu_initmem);
  CI(klu_int32_limit);
  CI(split);
  CI(omp_vectors);
  CI(joint_newton);
  CI(joint_refresh);
  CD(joint_atol_lam);
  CD(joint_noise_k);
  CD(joint_rho_lam);
  CI(joint_springs);
  CI(joint_hfull);
  CI(joint_planar);
  CHECK(!strcmp(g->joint_dense_drop, w->joint_dense_drop), "%s: joint_dense_drop '%s', expected '%s'", what,
        g->joint_dense_drop, w->joint_dense_drop);
#undef CI
#undef CD
}

/* Set name=value alone and compare with the defaults changed by the caller in want. */
static void one(const char *name, const char *value, const ks_tuning *want) {
  unset_ks();
  setenv(name, value, 1);
  ks_tuning got = ks_tuning_from_env();
  char what[128];
  snprintf(what, sizeof what, "%s='%s'", name, value);
  compare(what, &got, want);
  unsetenv(name);
}

int main(void) {
  unset_ks();
  ks_tuning d = defaults(), got = ks_tuning_from_env(), w;
  compare("no KS_* set", &got, &d);
  CHECK(isnan(got.atol_lam), "KS_ATOL_LAM unset: atol_lam %g, expected NaN (rtol)", got.atol_lam);

#define CASE(name, value, stmt) \
  do {                          \
    w = d;                      \
    stmt;                       \
    one(name, value, &w);       \
  } while (0)
  CASE("KS_FD_JACOBIAN", "1", w.fd_jacobian = 1);
  CASE("KS_ATOL_LAM", "1e-4", w.atol_lam = 1e-4);
  CASE("KS_ATOL_MU", "250", w.atol_mu = 250);
  CASE("KS_H_LAM", "0", w.h_lam = 0); /* off */
  CASE("KS_H_LAM", "", w.h_lam = 0);  /* empty: atof, 0 */
  CASE("KS_H_LAM", "2.5e-7", w.h_lam = 2.5e-7);
  CASE("KS_NLCONV", "0.05", w.nlconv = 0.05);
  CASE("KS_DCJ", "0.5", w.dcj = 0.5);
  CASE("KS_NOSCALE", "1", w.noscale = 1);
  CASE("KS_IDA_TEST", "1", w.ida_test = 1);
  CASE("KS_SS_FLOOR", "0.3", w.ss_floor = 0.3);
  CASE("KS_TAU_OFF", "0.01", w.tau_off = 0.01);
  CASE("KS_TAU_ON", "0.2", w.tau_on = 0.2);
  CASE("KS_RANK_HOLD", "7", w.rank_hold = 7);
  CASE("KS_RANK_DENSE_LIMIT", "1e5", w.rank_dense_limit = 1e5);
  CASE("KS_KLU_INITMEM", "1.5", w.klu_initmem = 1.5);
  CASE("KS_KLU_INT32_LIMIT", "1000", w.klu_int32_limit = 1000);
  CASE("KS_KLU_INT32_LIMIT", "", (void)0); /* empty: the default */
  CASE("KS_KLU_INT32_LIMIT", "5000000000", w.klu_int32_limit = 5000000000LL);
  CASE("KS_SPLIT", "1", w.split = 1);
  CASE("KS_SPLIT", "0", w.split = 0);
  CASE("KS_SPLIT", "2", w.split = 1); /* nonzero: forced on */
  CASE("KS_SPLIT", "", (void)0);      /* empty: auto */
  CASE("KS_OMP_VECTORS", "1", w.omp_vectors = 1);
  CASE("KS_OMP_VECTORS", "0", w.omp_vectors = 0);
  CASE("KS_OMP_VECTORS", "", (void)0);
  CASE("KS_JOINT_NEWTON", "dense", w.joint_newton = 2);
  CASE("KS_JOINT_NEWTON", "every", w.joint_newton = 1);
  CASE("KS_JOINT_NEWTON", "recursive", w.joint_newton = 0);
  CASE("KS_JOINT_NEWTON", "other", w.joint_newton = 0);
  CASE("KS_JOINT_NEWTON", "", w.joint_newton = 0); /* set but empty: recursive */
  CASE("KS_JOINT_REFRESH", "4", w.joint_refresh = 4);
  CASE("KS_JOINT_ATOL_LAM", "10", w.joint_atol_lam = 10);
  CASE("KS_JOINT_NOISE_K", "1e3", w.joint_noise_k = 1e3);
  CASE("KS_JOINT_RHO_LAM", "0.01", w.joint_rho_lam = 0.01);
  CASE("KS_JOINT_SPRINGS", "0", w.joint_springs = 0);
  CASE("KS_JOINT_SPRINGS", "1", (void)0);
  CASE("KS_JOINT_HFULL", "1", w.joint_hfull = 1);
  CASE("KS_JOINT_HFULL", "0", (void)0);
  CASE("KS_JOINT_PLANAR", "0", w.joint_planar = 0);
  CASE("KS_JOINT_PLANAR", "1", (void)0);
  CASE("KS_JOINT_DENSE_DROP", "lam_q,u_q", strcpy(w.joint_dense_drop, "lam_q,u_q"));
  /* longer than the 64-byte buffer: cut to 63 characters */
  static const char long_drop[] = "lam_q,u_q,q_q,u_u,lam_q,u_q,q_q,u_u,lam_q,u_q,q_q,u_u,lam_q,u_q,q_q,u_u";
  CASE("KS_JOINT_DENSE_DROP", long_drop, snprintf(w.joint_dense_drop, sizeof w.joint_dense_drop, "%.63s", long_drop));
#undef CASE

  /* several at once: each its own field */
  unset_ks();
  setenv("KS_SPLIT", "0", 1);
  setenv("KS_JOINT_NEWTON", "dense", 1);
  setenv("KS_TAU_OFF", "0.02", 1);
  setenv("KS_TAU_ON", "0.03", 1);
  got = ks_tuning_from_env();
  w = d;
  w.split = 0;
  w.joint_newton = 2;
  w.tau_off = 0.02;
  w.tau_on = 0.03;
  compare("four variables", &got, &w);
  /* read now, not cached: unset again gives the defaults back */
  unset_ks();
  got = ks_tuning_from_env();
  compare("unset again", &got, &d);
  return tu_result("tuning");
}
