/* Conservation and balance on the maximal path:
 *   energy     conservative double pendulum and 5-link chain (gen chain) over 10 s
 *              at rtol 1e-10, atol 1e-12: max |E - E0| < 1e-7 x the largest kinetic
 *              energy of the run; position violations < 1e-9 m and velocity
 *              violations < 1e-9 m/s at every step, in planar mode and on the 3-D
 *              path (speeds up to 13 m/s: IDA's own Newton test left the velocity
 *              rows at ~rtol |v|, 1.3-4.7e-9 m/s; newton_convergence.c's 0.8-2.1e-10);
 *   balance    the reported joint loads satisfy Newton-Euler on every body (sum of
 *              loads + applied = m a, moments about the mass centre = I ω̇ + ω × I ω)
 *              to 1e-8 of the body's weight scale, on the shipped scenes at several times.
 *
 *   test_conservation energy|balance SCENE_DIR */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include "model/kinematics.h"
#include "sim/sim_internal.h"
#include "base/spatial.h"

/* The chain scene of n rods as a string (caller frees). */
static char *chain_json(long n) {
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) return NULL;
  ks_gen_chain_write(f, n);
  fclose(f);
  return buf;
}

/* Energy drift and constraint violations over 10 s. */
static void energy_case(const char *label, const char *text, int is_path, int no_planar) {
  ks_sim_options o = tu_options(1e-10, 1e-12);
  o.reactions = 0;
  o.no_planar = no_planar;
  o.t_stop = 10.0;
  tu_run r;
  if (tu_open(&r, text, is_path, &o)) return;
  double T, V;
  ks_sim_energy(r.sim, &T, &V);
  double E0 = T + V, maxT = T, drift = 0, vmax = 0;
  for (int k = 1; k <= 1000; k++) {
    ks_error err;
    if (ks_sim_advance(r.sim, 0.01 * k, &err)) {
      CHECK(0, "%s: %s", label, err.text);
      break;
    }
    ks_sim_energy(r.sim, &T, &V);
    maxT = fmax(maxT, T);
    for (int b = 0; b < r.model->nbody; b++)
      vmax = fmax(vmax, ks_vec3_norm(ks_sim_v(r.sim) + r.model->body_vadr[b]));
    drift = fmax(drift, fabs(T + V - E0));
  }
  ks_sim_stats st;
  ks_sim_get_stats(r.sim, &st);
  printf("%s: max |E - E0| = %.3g (%.3g of max T = %.4g); violations %.3g m, %.3g m/s (max speed %.3g m/s); "
         "%ld steps\n", label, drift, drift / maxT, maxT, st.max_position_violation, st.max_velocity_violation,
         vmax, st.steps);
  CHECK(drift < 1e-7 * maxT, "%s: energy drift %.3g > 1e-7 x %.4g", label, drift, maxT);
  CHECK(st.max_position_violation < 1e-9, "%s: position violation %.3g", label, st.max_position_violation);
  CHECK(st.planar == !no_planar, "%s: planar mode %d", label, st.planar);
  CHECK(st.max_velocity_violation < 1e-9, "%s: velocity violation %.3g m/s at speeds up to %.3g m/s", label,
        st.max_velocity_violation, vmax);
  tu_close(&r);
}

/* Newton-Euler on every body from the reported loads at the current state. */
static double balance_error(tu_run *r) {
  ks_sim *s = r->sim;
  const ks_model *m = r->model;
  const double *q = ks_sim_q(s), *v = ks_sim_v(s);
  ks_maximal *e = &s->eng;
  /* accelerations from the 3-D acceleration-level system at this state (in
   * planar mode the loads come from the planar system: an independent check) */
  double *vdot = malloc(sizeof(double) * ((size_t)m->nv + 1)), *lam = malloc(sizeof(double) * ((size_t)m->nrow_active + 1));
  if (ks_maximal_accelerations(e, s->t, q, v, vdot, lam)) {
    free(vdot); free(lam);
    return INFINITY;
  }
  ks_maximal_kinematics(e, q, v);
  ks_maximal_forces(e, s->t, q, v);
  double worst = 0;
  double *sumF = calloc(3 * (size_t)m->nbody, sizeof(double)), *sumM = calloc(3 * (size_t)m->nbody, sizeof(double));
  for (int j = 0; j < m->njoint; j++) {
    char name[300];
    double F[3], M[3];
    static const char *lc[6] = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};
    for (int i = 0; i < 6; i++) {
      snprintf(name, sizeof name, "%s.%s", m->scene->joints[j].name, lc[i]);
      (i < 3 ? F : M)[i % 3] = tu_get(r, name);
    }
    double pC[3], FC[9];
    ks_joint_frame(m, j, 1, e->xpos, e->xmat, pC, FC);
    for (int side = 0; side < 2; side++) {
      int b = side ? m->joint_child[j] : m->joint_parent[j];
      if (b < 0) continue;
      double sg = side ? 1.0 : -1.0, arm[3], t[3];
      ks_vec3_sub(arm, pC, e->xpos + 3 * b);
      ks_vec3_cross(t, arm, F);
      for (int i = 0; i < 3; i++) {
        sumF[3 * b + i] += sg * F[i];
        sumM[3 * b + i] += sg * (M[i] + t[i]);
      }
    }
  }
  for (int b = 0; b < m->nbody; b++) {
    const double *a = vdot + m->body_vadr[b], *f = e->force + m->body_vadr[b];
    double scale = m->body_mass[b] * (1 + ks_vec3_norm(m->gravity));
    for (int i = 0; i < 3; i++) {
      double res = sumF[3 * b + i] + f[i] - m->body_mass[b] * a[i];
      worst = fmax(worst, fabs(res) / scale);
    }
    if (m->body_particle[b]) continue;
    /* moments in body axes: R^T sumM + applied = I ω̇ + ω × I ω */
    double mb[3], Iw[3], Ia[3], g[3];
    const double *w = v + m->body_vadr[b] + 3;
    ks_mat3_tmulvec(mb, e->xmat + 9 * b, sumM + 3 * b);
    ks_mat3_mulvec(Iw, m->body_inertia + 9 * b, w);
    ks_vec3_cross(g, w, Iw);
    ks_mat3_mulvec(Ia, m->body_inertia + 9 * b, a + 3);
    for (int i = 0; i < 3; i++) {
      double res = mb[i] + f[3 + i] - Ia[i] - g[i];
      worst = fmax(worst, fabs(res) / (scale * m->length_scale));
    }
  }
  free(sumF);
  free(sumM);
  free(vdot);
  free(lam);
  return worst;
}

/* The balance on a scene at several times. */
static void balance_case(const char *label, const char *text, int is_path) {
  ks_sim_options o = tu_options(1e-8, 1e-10);
  o.t_stop = 1.0;
  tu_run r;
  if (tu_open(&r, text, is_path, &o)) return;
  double worst = balance_error(&r);
  for (int k = 1; k <= 5; k++) {
    if (tu_advance(&r, 0.2 * k)) break;
    worst = fmax(worst, balance_error(&r));
  }
  printf("%s: Newton-Euler residual of the loads %.3g (relative)\n", label, worst);
  CHECK(worst < 1e-8, "%s: balance residual %.3g", label, worst);
  tu_close(&r);
}

int main(int argc, char **argv) {
  if (argc != 3) return 2;
  char path[4096];
  char *chain = chain_json(5);
  if (!strcmp(argv[1], "energy")) {
    snprintf(path, sizeof path, "%s/double_pendulum.json", argv[2]);
    energy_case("double pendulum (planar mode)", path, 1, 0);
    energy_case("chain of 5 (planar mode)", chain, 0, 0);
    energy_case("double pendulum (3-D)", path, 1, 1);
    energy_case("chain of 5 (3-D)", chain, 0, 1);
  } else if (!strcmp(argv[1], "balance")) {
    static const char *scenes[] = {"rhombic_linkage.json", "double_pendulum.json", "slider_crank.json",
                                   "four_bar.json"};
    for (size_t k = 0; k < sizeof scenes / sizeof scenes[0]; k++) {
      snprintf(path, sizeof path, "%s/%s", argv[2], scenes[k]);
      balance_case(scenes[k], path, 1);
    }
    balance_case("chain of 5", chain, 0);
  } else {
    free(chain);
    return 2;
  }
  free(chain);
  return tu_result(argv[1]);
}
