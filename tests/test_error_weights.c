/* IDA's error weights on the maximal engines (lib/src/error_weights.c)
 * against values worked out by hand: the weights 1 / (rtol |y| + atol) with
 * the multipliers' min(1, h / h_lam) scaling (h = 0, h < h_lam, h > h_lam,
 * negative h, h_lam = 0 off), the attainable-accuracy floor and its sequence
 * 1e3 .. 1e6 then 0, the step floor 1e-14 max(|t|, min(|tout|, 1)), the
 * multipliers' step scale, and the λ / μ tolerance factors of a ks_tuning.
 * Inputs are powers of two where the rule allows, so the answers are exact. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "integrate/error_weights.h"
#include "testutil.h"

/* w[i] == want[i] exactly for i < n. */
static void check_exact(const char *what, const double *w, const double *want, int n) {
  for (int i = 0; i < n; i++)
    CHECK(w[i] == want[i], "%s: w[%d] = %.17g, expected %.17g", what, i, w[i], want[i]);
}

/* The weights: coordinates and speeds before off_lam, multipliers from it. */
static void check_weights(void) {
  /* rtol 1/8, atol 1/2 on the first three and 1/4 on the last three:
   * 1 / (|y| / 8 + atol); unknowns 3.. are multipliers (off_lam 3) */
  const double y[6] = {8.0, -8.0, 0.0, 24.0, -4.0, 0.0};
  const double atol[6] = {0.5, 0.5, 0.5, 0.25, 0.25, 0.25};
  const double base[6] = {1.0 / 1.5, 1.0 / 1.5, 2.0, 1.0 / 3.25, 1.0 / 0.75, 4.0};
  double w[6], want[6];

  /* a step at or above h_lam: every unknown's plain weight */
  ks_error_weights(y, w, 6, 3, 0.125, atol, 0x1p-20, 0x1p-20);
  check_exact("h = h_lam", w, base, 6);
  ks_error_weights(y, w, 6, 3, 0.125, atol, 1.0, 0x1p-20);
  check_exact("h > h_lam", w, base, 6);
  /* h_lam = 0: scaling off even at h = 0 */
  ks_error_weights(y, w, 6, 3, 0.125, atol, 0.0, 0.0);
  check_exact("h_lam = 0", w, base, 6);

  /* h = h_lam / 4: the multipliers' weights times 1/4, the others unchanged */
  memcpy(want, base, sizeof want);
  for (int i = 3; i < 6; i++) want[i] = base[i] * 0.25;
  ks_error_weights(y, w, 6, 3, 0.125, atol, 0x1p-22, 0x1p-20);
  check_exact("h = h_lam / 4", w, want, 6);
  /* the step's sign does not matter (|h|) */
  ks_error_weights(y, w, 6, 3, 0.125, atol, -0x1p-22, 0x1p-20);
  check_exact("h = -h_lam / 4", w, want, 6);

  /* before the first step (h = 0): the multipliers hardly count, 1e-300 / h_lam */
  ks_error_weights(y, w, 6, 3, 0.125, atol, 0.0, 1e-6);
  for (int i = 0; i < 3; i++) CHECK(w[i] == base[i], "h = 0: w[%d] = %.17g, expected %.17g", i, w[i], base[i]);
  for (int i = 3; i < 6; i++) {
    double e = base[i] * (1e-300 / 1e-6);
    CHECK(fabs(w[i] - e) <= 1e-15 * e && w[i] > 0 && w[i] < 1e-290, "h = 0: w[%d] = %.17g, expected %.17g", i,
          w[i], e);
  }

  /* off_lam = n: no multipliers, nothing scaled; off_lam = 0: all scaled */
  ks_error_weights(y, w, 6, 6, 0.125, atol, 0x1p-22, 0x1p-20);
  check_exact("off_lam = n", w, base, 6);
  for (int i = 0; i < 6; i++) want[i] = base[i] * 0.25;
  ks_error_weights(y, w, 6, 0, 0.125, atol, 0x1p-22, 0x1p-20);
  check_exact("off_lam = 0", w, want, 6);

  /* n = 0: nothing written */
  w[0] = -1;
  ks_error_weights(y, w, 0, 0, 0.125, atol, 1.0, 1.0);
  CHECK(w[0] == -1, "n = 0 wrote w[0] = %g", w[0]);
}

/* The attainable-accuracy floor: 1 / (1 / w + floor) on the first n only. */
static void check_floor(void) {
  double w[4] = {0.5, 0.25, 2.0, 0.5};
  const double floor[4] = {2.0, 0.0, 0.5, 100.0};
  const double want[4] = {0.25, 0.25, 1.0, 0.5}; /* 1/(2+2), unchanged, 1/(0.5+0.5), past n */
  ks_error_weights_floor(w, floor, 3);
  check_exact("floor", w, want, 4);

  /* the floor's steps: 1e3, 1e4, 1e5, 1e6, then none */
  const double seq[5] = {1e3, 1e4, 1e5, 1e6, 0.0};
  double k = 0;
  for (int i = 0; i < 5; i++) {
    k = ks_floor_next(k);
    CHECK(k == seq[i], "floor step %d: %.17g, expected %.17g", i + 1, k, seq[i]);
  }
  CHECK(KS_FLOOR_K_MAX == 1e6, "KS_FLOOR_K_MAX %g", KS_FLOOR_K_MAX);
  CHECK(ks_floor_next(1e7) == 0.0, "past the last: %g", ks_floor_next(1e7));
  CHECK(ks_floor_next(5e5) == 5e6, "after 5e5: %g", ks_floor_next(5e5));
}

/* The step floor and the multipliers' step scale. */
static void check_steps(void) {
  struct { double t, tout, want; } c[] = {
    {0.0, 0.5, 1e-14 * 0.5},     /* start: the output time below 1 */
    {0.0, 10.0, 1e-14},          /* start: min(|tout|, 1) */
    {0.25, 0.5, 1e-14 * 0.5},    /* tout still larger */
    {3.0, 4.0, 1e-14 * 3.0},     /* the time reached */
    {-3.0, -2.0, 1e-14 * 3.0},   /* |t| */
    {1e9, 1e9 + 1, 1e-14 * 1e9}, /* a long run: 1e-5 at t = 1e9 */
    {0.0, 0.0, 0.0},
  };
  for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
    double h = ks_min_step(c[i].t, c[i].tout);
    CHECK(h == c[i].want, "ks_min_step(%g, %g) = %.17g, expected %.17g", c[i].t, c[i].tout, h, c[i].want);
  }

  ks_sim_options o;
  ks_sim_options_default(&o);
  o.t_stop = 8.0; /* the run's end time */
  CHECK(ks_lam_step_scale(0.25, &o, 100.0) == 2.0, "h_lam with t_stop: %g", ks_lam_step_scale(0.25, &o, 100.0));
  o.t_stop = 0; /* no end time: the output time */
  CHECK(ks_lam_step_scale(0.25, &o, -4.0) == 1.0, "h_lam of tout: %g", ks_lam_step_scale(0.25, &o, -4.0));
  CHECK(ks_lam_step_scale(0.0, &o, 4.0) == 0.0, "h_lam off: %g", ks_lam_step_scale(0.0, &o, 4.0));
}

/* The λ and μ tolerance factors of a ks_tuning. */
static void check_factors(void) {
  ks_tuning t;
  memset(&t, 0, sizeof t);
  t.atol_lam = NAN; /* unset: rtol */
  t.atol_mu = 1e6;
  CHECK(ks_lam_atol_factor(&t, 1e-8, 1.0) == 1e-8, "λ factor, rtol: %g", ks_lam_atol_factor(&t, 1e-8, 1.0));
  CHECK(ks_lam_atol_factor(&t, 0.125, 100.0) == 12.5, "λ factor, relaxed: %g", ks_lam_atol_factor(&t, 0.125, 100.0));
  t.atol_lam = 0.5; /* set: replaces rtol */
  CHECK(ks_lam_atol_factor(&t, 1e-8, 4.0) == 2.0, "λ factor, atol_lam: %g", ks_lam_atol_factor(&t, 1e-8, 4.0));
  CHECK(ks_mu_atol_factor(&t) == 1e6, "μ factor: %g", ks_mu_atol_factor(&t));
  t.atol_mu = 3.0;
  CHECK(ks_mu_atol_factor(&t) == 3.0, "μ factor, set: %g", ks_mu_atol_factor(&t));
  ks_tuning d = ks_tuning_from_env(); /* the defaults the driver uses (no KS_ATOL_* in ctest's environment) */
  if (!getenv("KS_ATOL_LAM") && !getenv("KS_ATOL_MU")) {
    CHECK(ks_lam_atol_factor(&d, 1e-7, 1.0) == 1e-7, "default λ factor: %g", ks_lam_atol_factor(&d, 1e-7, 1.0));
    CHECK(ks_mu_atol_factor(&d) == 1e6, "default μ factor: %g", ks_mu_atol_factor(&d));
  }
}

int main(void) {
  check_weights();
  check_floor();
  check_steps();
  check_factors();
  return tu_result("error_weights");
}
