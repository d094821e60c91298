/* Loop closures on the joint-coordinate path (issue #6 phase 2: joint_loops.c,
 * the loop rows of joint_linsol.c and joint_engine.c), against exact solutions,
 * the IFToMM Test Set and the maximal-coordinate path.
 *
 *   test_joint_loops CASE SCENE_DIR
 *
 * rhombic   the rhombic linkage on --formulation joint at rtol 1e-10, atol 1e-12:
 *           θ, θ̇, θ̈ against eq. (83) within 1e-7 every 0.01 s over [0, 1] s
 *           (measured ~1e-9); the closure rows at round-off (1e-12) all along.
 * andrews   Andrews' squeezer on the joint path at rtol 1e-10, atol 1e-12: the
 *           Test Set's seven angles at t = 0.03 to 7 significant digits (as
 *           test_iftomm.c requires of the maximal path), and the consistent start:
 *           β̈, Θ̈ and the Test Set multipliers at t = 0 to 1e-9.
 * compare   four_bar, slider_crank, iftomm_andrews, iftomm_bricard, rhombic and a
 *           3-D scene with distance links and a floating body, over [0, 1] s or the
 *           scene's t_end if shorter (Andrews: 0.03 s): two checks, as
 *           test_joint_engine.c makes them for trees —
 *             same states: the joint path integrates (rtol 1e-9); at each output
 *               time the maximal path's acceleration-level KKT solve
 *               (ks_maximal_accelerations) at the joint path's state gives the
 *               joint accelerations and, from its multipliers, the determinate
 *               loads: within 1e-8 (two different linear solves; measured 1e-12
 *               or better);
 *             trajectories: both integrate at rtol 1e-9, atol 1e-11: joint
 *               q, u, x within 1000 rtol of each other, accelerations and
 *               determinate loads 10x that (the header of test_joint_engine.c
 *               explains why a 1 s run's global error reaches 10-200 rtol).
 *           Scaled by the largest |value| of each group (at least 1, the weight
 *           of the mechanism for forces, times the length scale for moments).
 *           Determinate load components: those the constraint rows fix, i.e. whose
 *           functional of the multipliers of all rows (dependent ones included) is
 *           orthogonal to the self-stresses (null space of Bᵀ, by LAPACK's SVD of
 *           the dense B at the compared state); the others (out-of-plane loads of
 *           planar loops built from 3-D joints) are a choice of each path.
 * scenes    every scene in SCENE_DIR and the generators (chain 4, tree 3x2, rope 4,
 *           fourbars 3, ladder 2) through both paths: both checks above
 *           (rtol 1e-9 joint; maximal at the tightest rtol in 1e-9 .. 1e-6 at
 *           which it starts: 3-D scenes fail to start below 1e-7 there,
 *           test_joint_engine.c), tolerance 1000 x the maximal rtol (10^4 on the
 *           slider-crank, see traj_tol); the IFToMM pendulum's particle is a
 *           floating 3-DOF root of the joint path. Where the
 *           maximal path's rank monitor switches rows off (gen fourbars and
 *           ladder pass through the configuration with every bar horizontal,
 *           t ~ 0.7 s) it is no reference after that (nor where it fails there);
 *           compared up to there (at least half the run). Past it the joint path at rtol 1e-9 stays within
 *           3e-8 of itself at 1e-11 (fourbars 3), the maximal one moves 2e-4.
 * jacobian  finite-difference checks of the new blocks on random off-constraint
 *           states of four scenes (rhombic, Bricard, the distance loops, the IFToMM
 *           pendulum: a particle as a floating 3-DOF root on two distance links): J_c u (from body twists) against the central
 *           difference of φ_c along q̇ = K u; the dense J_c (Newton matrix) against
 *           J_c u; the O(N) J_cᵀ c against the dense product; the row
 *           accelerations J_c u̇ + J̇_c u against the central difference of J_c u
 *           along (K u, u̇). Relative 1e-6 (differences at step 1e-5: truncation
 *           ~1e-10, round-off ~1e-11).
 * singular  gen fourbars --n 8 on the joint path at rtol 1e-11, atol 1e-13 over
 *           [0, 1.5] s, through both flat configurations (every bar horizontal,
 *           t = 0.72 and 1.24 s), where the closure x-rows become dependent: it
 *           completes (before the noise floor of joint_rank.h it failed at
 *           t = 0.72 s: IDA_CONV_FAIL at h = 2e-13), the cranks ground0 and
 *           ground8 every 0.01 s within 1e-7 rad of the mechanism's 1-DOF
 *           equation α̈ = −g cos α ((n + 1)/2 + n) / ((n + 1)/3 + n), by RK4 at
 *           h = 1e-4 (bench_precision's fourbars reference; truncation ~1e-13):
 *           measured 7.5e-10 (rtol 1e-9 before: 3e-8 at 1 s on gen fourbars
 *           --n 40), and closure violations |φ| < 1e-10, |J u| < 1e-8 (measured
 *           1.1e-14, 7.3e-12; the floor lets the passage's steps meet the state
 *           only to ~1e-9, bench fourbars40 1e-11: |J u| 3.9e-10).
 * newton    IDA's counters with the O(N) Newton matrix (the terms joint_linsol.h
 *           lists dropped) against the exact dense finite-difference matrix on the
 *           loop scenes at rtol 1e-8 over [0, 1] s (Andrews: its 0.03 s): steps within
 *           20 % + 5 and the end state within 1000 rtol. */
#define _POSIX_C_SOURCE 200809L
#include "testrand.h"
#include "testsim.h"

#include <dirent.h>

#include "engine/joint/joint_engine.h"
#include "engine/joint/joint_linsol.h"
#include "engine/joint/joint_loops.h"
#include "model/joint_rows.h"
#include "engine/joint/joint_tree.h"
#include "kanesim/exact.h"
#include "model/kinematics.h"
#include "model/maximal.h"
#include "base/spatial.h"

#define DT 0.01

void dgesvd_(const char *jobu, const char *jobvt, const int *m, const int *n, double *a, const int *lda, double *s,
             double *u, const int *ldu, double *vt, const int *ldvt, double *work, const int *lwork, int *info,
             size_t l1, size_t l2);

/* A 3-D loop: a rod on a spherical joint, a second rod hanging from it on a
 * universal joint, a floating brick tied to the second rod's tip and to the
 * ground by distance links (no tree joint places it), and a distance link
 * from the first rod back to the ground. */
static const char *distance_json =
    "{\"name\": \"3-D distance loops\", \"gravity\": [0, -9.81, 0],"
    " \"bodies\": ["
    "  {\"name\": \"a\", \"mass\": 1, \"inertia\": [0.001, 0.08, 0.08], \"position\": [0.5, 0, 0]},"
    "  {\"name\": \"b\", \"mass\": 0.7, \"inertia\": [0.02, 0.05, 0.06], \"position\": [1.0, -0.5, 0]},"
    "  {\"name\": \"c\", \"mass\": 0.5, \"inertia\": [0.01, 0.02, 0.03], \"position\": [1.0, -1.5, 0.3],"
    "   \"velocity\": [0, 0, 0.5], \"angular_velocity\": [0.3, 0.2, 0.1]}],"
    " \"joints\": ["
    "  {\"name\": \"ball\", \"type\": \"spherical\", \"parent\": \"ground\", \"child\": \"a\","
    "   \"child_frame\": {\"position\": [-0.5, 0, 0]}, \"u0\": [0.5, 0.3, -0.2]},"
    "  {\"name\": \"cross\", \"type\": \"universal\", \"parent\": \"a\", \"child\": \"b\","
    "   \"parent_frame\": {\"position\": [0.5, 0, 0]}, \"child_frame\": {\"position\": [0, 0.5, 0]},"
    "   \"q0\": [0, 0], \"u0\": [0.4, -0.3]},"
    "  {\"name\": \"tie\", \"type\": \"distance\", \"parent\": \"b\", \"child\": \"c\","
    "   \"parent_frame\": {\"position\": [0, -0.5, 0]}, \"child_frame\": {\"position\": [0, 0.2, 0]}},"
    "  {\"name\": \"stay\", \"type\": \"distance\", \"parent\": \"ground\", \"child\": \"c\","
    "   \"parent_frame\": {\"position\": [1.5, -1.2, 0.3]}, \"child_frame\": {\"position\": [0.1, 0, 0]}},"
    "  {\"name\": \"guy\", \"type\": \"distance\", \"parent\": \"a\", \"child\": \"ground\","
    "   \"parent_frame\": {\"position\": [0.2, 0, 0]}, \"child_frame\": {\"position\": [0.7, 0.8, 0.4]}}],"
    " \"simulation\": {\"t_end\": 1.0, \"dt_out\": 0.01}}";

/* ------------------------------------------------------------ runs */

/* Open a scene (text or file) on formulation f at rtol, atol rtol/100. */
static int open_f(tu_run *r, const char *text_or_path, int is_path, int f, double rtol) {
  ks_sim_options o = tu_options(rtol, rtol * 1e-2);
  o.formulation = f;
  o.t_stop = 1.0;
  return tu_open(r, text_or_path, is_path, &o);
}

/* Scene file path. */
static void scene_path(char *buf, size_t n, const char *dir, const char *name) {
  snprintf(buf, n, "%s/%s", dir, name);
}

/* Whether each joint's six load components (njoint x 6) are determinate at the
 * maximal state q: the component's multiplier functional is orthogonal to every
 * self-stress λ (Bᵀ λ = 0, B all rows x nv). With lam_full (nrow, may be NULL):
 * the components' values for those multipliers into load (njoint x 6).
 * Returns 0 or -1 (no memory / LAPACK). */
static int determinate(const ks_model *m, const double *q, int *det, const double *lam_full, double *load) {
  int nr = m->nrow, nv = m->nv, info = 0;
  double *xpos = calloc(3 * (size_t)m->nbody + 3, sizeof(double)), *xmat = calloc(9 * (size_t)m->nbody + 9, sizeof(double));
  double *B = calloc((size_t)nr * nv + 1, sizeof(double)), *U = calloc((size_t)nr * nr + 1, sizeof(double));
  double *sv = calloc((size_t)(nr < nv ? nr : nv) + 1, sizeof(double)), *ell = calloc((size_t)nr + 1, sizeof(double));
  int lwork = 10 * (nr + nv) + 100;
  double *work = malloc(sizeof(double) * (size_t)lwork), vt = 0;
  int rc = 0;
  if (!xpos || !xmat || !B || !U || !sv || !ell || !work) { rc = -1; goto done; }
  ks_body_poses(m, q, xpos, xmat);
  for (int r = 0; r < nr; r++) {
    double phi, J[12];
    ks_row_eval(m, r, xpos, xmat, &phi, J, J + 6);
    int j = m->row_joint[r];
    for (int s = 0; s < 2; s++) {
      int b = s ? m->joint_child[j] : m->joint_parent[j];
      if (b < 0) continue;
      for (int c = 0; c < (m->body_particle[b] ? 3 : 6); c++) B[(size_t)(m->body_vadr[b] + c) * nr + r] += J[6 * s + c];
    }
  }
  int one = 1;
  dgesvd_("A", "N", &nr, &nv, B, &nr, sv, U, &nr, &vt, &one, work, &lwork, &info, 1, 1);
  if (info) { rc = -1; goto done; }
  int rank = 0, ns = nr < nv ? nr : nv;
  for (int k = 0; k < ns; k++) rank += sv[k] > 1e-9 * sv[0];
  for (int j = 0; j < m->njoint; j++) {
    int a = m->joint_parent[j], b = m->joint_child[j], side = b >= 0, body = side ? b : a;
    double pC[3], FC[9];
    ks_joint_frame(m, j, 1, xpos, xmat, pC, FC);
    for (int c = 0; c < 6; c++) {
      memset(ell, 0, sizeof(double) * (size_t)nr);
      double norm = 0;
      for (int k = 0; k < m->joint_nrow[j]; k++) {
        int r = m->joint_rowadr[j] + k;
        double phi, J[12], lin[3], mw[3] = {0, 0, 0}, arm[3], t[3];
        ks_row_eval(m, r, xpos, xmat, &phi, J, J + 6);
        memcpy(lin, J + 6 * side, sizeof lin);
        if (!m->body_particle[body]) ks_mat3_mulvec(mw, xmat + 9 * body, J + 6 * side + 3);
        ks_vec3_sub(arm, xpos + 3 * body, pC);
        ks_vec3_cross(t, arm, lin);
        ks_vec3_add(mw, mw, t);
        ell[r] = (side ? 1.0 : -1.0) * (c < 3 ? lin[c] : mw[c - 3]); /* child is the ground: output.c's sign */
        norm += ell[r] * ell[r];
      }
      double worst = 0;
      for (int k = rank; k < nr; k++) {
        double s = 0;
        for (int r = 0; r < nr; r++) s += ell[r] * U[(size_t)k * nr + r];
        worst = fmax(worst, fabs(s));
      }
      det[6 * j + c] = norm == 0 || worst <= 1e-7 * sqrt(norm);
      if (lam_full) {
        double v = 0;
        for (int r = 0; r < nr; r++) v += ell[r] * lam_full[r];
        load[6 * j + c] = v;
      }
    }
  }
done:
  free(xpos); free(xmat); free(B); free(U); free(sv); free(ell); free(work);
  return rc;
}

/* Both paths on a scene (joint at rtol, maximal at rtol_max) over [0, 1] s (or the
 * scene's t_end if shorter), 101 rows; in
 * state mode the maximal row is computed at the joint path's state. Scaled
 * group differences within tol (accelerations and loads 10 tol in trajectory
 * mode), load components only where determinate. Returns the largest. */
static double compare(const char *label, const char *text_or_path, int is_path, int state, double rtol,
                      double rtol_max, double tol) {
  tu_run J, M;
  if (open_f(&J, text_or_path, is_path, KS_FORMULATION_JOINT, rtol)) return INFINITY;
  if (open_f(&M, text_or_path, is_path, KS_FORMULATION_MAXIMAL, rtol_max)) {
    tu_close(&J);
    return INFINITY;
  }
  const ks_model *m = J.model;
  ks_error err = {0};
  if (state && !tu_engine_is(M.sim, "maximal")) { /* the maximal path runs another engine (planar mode): no KKT state to set */
    printf("%s (same states): the maximal path has no IDA state of its own here; skipped\n", label);
    tu_close(&J);
    tu_close(&M);
    return 0;
  }
  /* [0, 1] s, or the scene's own shorter span (Andrews' squeezer: 0.03 s, the
   * Test Set's, in which the crank already turns 15 rad) */
  double t_end = J.scene->has_t_end && J.scene->t_end < 1.0 ? J.scene->t_end : 1.0, dt = t_end / 100;
  CHECK(J.ncol == M.ncol, "%s: %d and %d columns", label, J.ncol, M.ncol);
  int nc = J.ncol, *grp = malloc(sizeof(int) * (size_t)nc), *det = malloc(sizeof(int) * 6 * (size_t)m->njoint + 6);
  for (int c = 0; c < nc; c++) grp[c] = tu_column_group(ks_sim_column_name(J.sim, c));
  int load0 = nc - 6 * m->njoint; /* first load column */
  double diff[6] = {0}, big[6] = {0}, worst_t[6] = {0};
  int worst_col[6] = {0}, ndet = 0, nind = 0;
  double t_cmp = 0; /* compared up to */
  for (int k = 0; k <= 100; k++) {
    double t = k * dt;
    if (k > 0) {
      if (ks_sim_advance(J.sim, t, &err)) {
        CHECK(0, "%s: %s", label, err.text);
        break;
      }
      int mfail = !state && ks_sim_advance(M.sim, t, &err);
      ks_sim_stats ms;
      ks_sim_get_stats(M.sim, &ms);
      if (mfail || (!state && ms.rank_switches > 0)) { /* the maximal path switched rows off near a
                                                         rank change (or failed there): no reference
                                                         from here */
        printf("%s: the maximal path %s before t = %.3g: compared up to %.3g\n", label,
               mfail ? "failed" : "switched rows off", t, t_cmp);
        if (mfail) printf("  (%s)\n", err.text);
        CHECK(t_cmp >= 0.5 * t_end, "%s: compared only up to t = %.3g", label, t_cmp);
        break;
      }
      if (ks_sim_output_row(J.sim, J.row, &err)) {
        CHECK(0, "%s: %s", label, err.text);
        break;
      }
    }
    if (state) tu_sim_set_state(M.sim, t, ks_sim_q(J.sim), ks_sim_v(J.sim));
    if (k > 0 || state) {
      if (ks_sim_output_row(M.sim, M.row, &err)) {
        CHECK(0, "%s: %s", label, err.text);
        break;
      }
    }
    if (determinate(m, ks_sim_q(M.sim), det, NULL, NULL)) {
      CHECK(0, "%s: determinacy", label);
      break;
    }
    t_cmp = t;
    for (int c = 1; c < nc; c++) {
      int g = grp[c];
      if (c >= load0) {
        int d = det[c - load0];
        if (k == 0) d ? ndet++ : nind++;
        if (!d) continue;
      }
      double d = fabs(J.row[c] - M.row[c]);
      big[g] = fmax(big[g], fabs(M.row[c]));
      if (!(d <= diff[g])) {
        diff[g] = isnan(d) ? INFINITY : d;
        worst_col[g] = c;
        worst_t[g] = t;
      }
    }
  }
  double W = 0;
  for (int b = 0; b < m->nbody; b++) W += m->body_mass[b];
  W = fmax(1.0, W * ks_vec3_norm(m->gravity));
  double L0 = fmax(1.0, m->length_scale), worst = 0;
  double scale[6] = {fmax(1, big[0]), fmax(1, big[1]), fmax(1, big[2]), L0, fmax(W, big[4]), fmax(W * L0, big[5])};
  ks_sim_stats sj, sm;
  ks_sim_get_stats(J.sim, &sj);
  ks_sim_get_stats(M.sim, &sm);
  printf("%s (%s, rtol joint %.0e, maximal %.0e): steps joint %ld, maximal %ld; load components determinate %d, "
         "indeterminate %d\n", label, state ? "same states" : "trajectories", rtol, rtol_max, sj.steps, sm.steps,
         ndet, nind);
  for (int g = 0; g < 6; g++) {
    if (big[g] == 0 && diff[g] == 0) continue;
    if (state && g != 2 && g < 4) continue; /* same states: the dynamics alone */
    double e = diff[g] / scale[g], tg = !state && (g == 2 || g >= 4) ? 10 * tol : tol;
    worst = fmax(worst, e);
    printf("  %-2s %.3e of %-8.3g (at %s, t = %.2f)  tol %.0e\n", tu_group_name[g], e, scale[g],
           ks_sim_column_name(J.sim, worst_col[g]), worst_t[g], tg);
    CHECK(e <= tg, "%s: %s columns differ by %.3e (scaled) > %.0e at %s, t = %.2f", label, tu_group_name[g], e, tg,
          ks_sim_column_name(J.sim, worst_col[g]), worst_t[g]);
  }
  CHECK(sj.max_position_violation < 1e-8 && sj.max_velocity_violation < 1e-6,
        "%s: joint path closure violation %.3g (position), %.3g (velocity)", label, sj.max_position_violation,
        sj.max_velocity_violation);
  free(grp);
  free(det);
  tu_close(&J);
  tu_close(&M);
  return worst;
}

/* The dynamics alone: the joint path integrates (rtol 1e-9) and at each output
 * time the maximal path's acceleration-level KKT solve (ks_maximal_accelerations,
 * whatever engine ks_sim would run) at the joint path's state gives the joint
 * accelerations (ks_joint_rates_accels) and, from its multipliers (dependent rows
 * zero), every determinate load component. Scaled as compare(); within tol. */
static double same_states(const char *label, const char *text_or_path, int is_path, double tol) {
  tu_run J;
  if (open_f(&J, text_or_path, is_path, KS_FORMULATION_JOINT, 1e-9)) return INFINITY;
  const ks_model *m = J.model;
  ks_maximal e;
  if (ks_maximal_init(&e, m)) {
    CHECK(0, "%s: ks_maximal_init", label);
    tu_close(&J);
    return INFINITY;
  }
  double t_end = J.scene->has_t_end && J.scene->t_end < 1.0 ? J.scene->t_end : 1.0, dt = t_end / 100;
  double *vdot = calloc((size_t)m->nv + 1, sizeof(double)), *lam = calloc((size_t)m->nrow_active + 1, sizeof(double));
  double *lam_full = calloc((size_t)m->nrow + 1, sizeof(double)), *load = calloc(6 * (size_t)m->njoint + 1, sizeof(double));
  int *det = calloc(6 * (size_t)m->njoint + 1, sizeof(int)), load0 = J.ncol - 6 * m->njoint;
  double da = 0, df = 0, dm = 0, ba = 0, bf = 0, bm = 0;
  ks_error err = {0};
  for (int k = 0; k <= 100; k++) {
    double t = k * dt;
    if (k > 0 && tu_advance(&J, t)) break;
    const double *q = ks_sim_q(J.sim), *v = ks_sim_v(J.sim);
    if (ks_maximal_accelerations(&e, t, q, v, vdot, lam)) {
      CHECK(0, "%s: singular KKT at t = %.3g", label, t);
      break;
    }
    for (int r = 0; r < m->nrow; r++) lam_full[r] = m->row_active[r] >= 0 ? lam[m->row_active[r]] : 0.0;
    if (determinate(m, q, det, lam_full, load)) break;
    int c = 1;
    for (int j = 0; j < m->njoint; j++) {
      int nq = m->joint_nq[j], nu = m->joint_nu[j];
      if (nq == 0) continue;
      double uj[6], aj[6];
      ks_joint_rates_accels(m, j, q, v, vdot, uj, aj);
      c += nq + nu;
      for (int i = 0; i < nu; i++, c++) {
        da = fmax(da, fabs(J.row[c] - aj[i]));
        ba = fmax(ba, fabs(aj[i]));
      }
    }
    for (int i = 0; i < 6 * m->njoint; i++) {
      if (!det[i]) continue;
      double d = fabs(J.row[load0 + i] - load[i]), *dd = i % 6 < 3 ? &df : &dm, *bb = i % 6 < 3 ? &bf : &bm;
      *dd = fmax(*dd, d);
      *bb = fmax(*bb, fabs(load[i]));
    }
  }
  double W = 0;
  for (int b = 0; b < m->nbody; b++) W += m->body_mass[b];
  W = fmax(1.0, W * ks_vec3_norm(m->gravity));
  double L0 = fmax(1.0, m->length_scale);
  double ea = da / fmax(1, ba), ef = df / fmax(W, bf), em = dm / fmax(W * L0, bm);
  printf("%s (same states, KKT of the maximal path at the joint path's states): a %.3e, F %.3e, M %.3e (scaled)  "
         "tol %.0e\n", label, ea, ef, em, tol);
  CHECK(ea <= tol && ef <= tol && em <= tol, "%s: same states: a %.3e F %.3e M %.3e > %.0e", label, ea, ef, em, tol);
  (void)err;
  free(vdot); free(lam); free(lam_full); free(load); free(det);
  ks_maximal_free(&e);
  tu_close(&J);
  return fmax(ea, fmax(ef, em));
}

/* The tightest rtol in 1e-9 .. 1e-6 at which the maximal path gets through its
 * first 0.01 s (it fails to start below 1e-7 on several 3-D scenes;
 * test_joint_engine.c). */
static double maximal_rtol(const char *text_or_path, int is_path) {
  double r = 1e-9;
  for (; r < 1e-6; r *= 10) {
    tu_run t;
    ks_sim_options o = tu_options(r, r * 1e-2);
    int fails0 = tu_failures;
    int rc = tu_open(&t, text_or_path, is_path, &o);
    ks_error err = {0};
    if (!rc) rc = ks_sim_advance(t.sim, DT, &err);
    tu_close(&t);
    tu_failures = fails0; /* a failed start is an answer here, not a test failure */
    if (!rc) break;
  }
  return r;
}

/* Trajectory tolerance for a scene at the maximal path's rtol: 1000 rtol, and
 * 10^4 rtol for the slider-crank, whose dead points amplify the global error of
 * either path: each one's own error at rtol 1e-9 against its run at rtol 1e-11 is
 * 1.9e-6 of the largest rate (rod_pin.u, t = 0.96 s; joint and maximal alike). */
static double traj_tol(const char *label, double rm) {
  return (strstr(label, "slider_crank") ? 1e4 : 1e3) * rm;
}

/* Both checks on one scene. */
static void both(const char *label, const char *text_or_path, int is_path) {
  same_states(label, text_or_path, is_path, 1e-8);
  double rm = maximal_rtol(text_or_path, is_path);
  compare(label, text_or_path, is_path, 0, 1e-9, rm, traj_tol(label, rm));
}

/* ------------------------------------------------------------ cases */

/* The rhombic linkage against eq. (83). */
static void case_rhombic(const char *dir) {
  char path[4096];
  scene_path(path, sizeof path, dir, "rhombic_linkage.json");
  tu_run r;
  ks_sim_options o = tu_options(1e-10, 1e-12);
  o.formulation = KS_FORMULATION_JOINT;
  if (tu_open(&r, path, 1, &o)) return;
  const double ell = 0.5, g = 9.81, theta0 = 0.3490658503988659, omega = sqrt(6 * g / (5 * ell));
  double worst[3] = {0, 0, 0};
  for (int k = 0; k <= 100; k++) {
    if (k > 0 && tu_advance(&r, k * DT)) break;
    double e[3], v[3] = {tu_get(&r, "pin1.q"), tu_get(&r, "pin1.u"), tu_get(&r, "pin1.a")};
    ks_exact_pendulum(theta0, omega, k * DT, e, e + 1, e + 2);
    for (int i = 0; i < 3; i++) worst[i] = fmax(worst[i], fabs(v[i] - e[i]));
    /* the closure joint's own coordinate is θ too (rods 1 and 3 parallel) */
    CHECK(fabs(tu_get(&r, "pin4.q") - v[0]) < 1e-9, "pin4.q %.12g vs pin1.q %.12g", tu_get(&r, "pin4.q"), v[0]);
  }
  ks_sim_stats st;
  ks_sim_get_stats(r.sim, &st);
  printf("rhombic joint path, rtol 1e-10: max |error| vs eq. (83): theta %.3g, theta' %.3g, theta'' %.3g; %ld steps; "
         "closure |phi| %.3g, |J u| %.3g\n", worst[0], worst[1], worst[2], st.steps, st.max_position_violation,
         st.max_velocity_violation);
  CHECK(st.formulation == KS_FORMULATION_JOINT, "ran on %d", st.formulation);
  for (int i = 0; i < 3; i++) CHECK(worst[i] < 1e-7, "error %d = %.3g", i, worst[i]);
  CHECK(st.max_position_violation < 1e-12 && st.max_velocity_violation < 1e-11, "violations %.3g %.3g",
        st.max_position_violation, st.max_velocity_violation);
  tu_close(&r);
}

/* Andrews' squeezer on the joint path: start and the Test Set values at t = 0.03. */
static void case_andrews(const char *dir) {
  static const char *joint[7] = {"O", "R", "B", "F", "A5", "G", "A7"};
  static const double a0[2] = {14222.4439199541138705911625887, -10666.8329399655854029433719415};
  static const double lam0[2] = {98.5668703962410896057654982170, -6.12268834425566265503114393122};
  static const double ref[7] = {0.1581077119629904e+2,  -0.1575637105984298e+2, 0.4082224013073101e-1,
                                -0.5347301163226948e+0, 0.5244099658805304e+0,  0.5347301163226948e+0,
                                0.1048080741042263e+1};
  char path[4096], c[64];
  scene_path(path, sizeof path, dir, "iftomm_andrews.json");
  tu_run r;
  ks_sim_options o = tu_options(1e-10, 1e-12);
  o.formulation = KS_FORMULATION_JOINT;
  if (tu_open(&r, path, 1, &o)) return;
  double b = tu_get(&r, "O.a"), th = tu_get(&r, "R.a"), fx = tu_get(&r, "E3.Fx"), fy = tu_get(&r, "E3.Fy");
  printf("andrews joint path t=0: beta'' %.15g theta'' %.15g, K2 -> K3 at E (%.15g, %.15g)\n", b, th, fx, fy);
  CHECK(fabs(b - a0[0]) < 1e-9 * fabs(a0[0]) && fabs(th - a0[1]) < 1e-9 * fabs(a0[0]), "accelerations at t = 0");
  CHECK(fabs(fx - lam0[0]) < 1e-9 * fabs(lam0[0]) && fabs(fy - lam0[1]) < 1e-9 * fabs(lam0[0]), "multipliers at t = 0");
  for (int k = 1; k <= 30; k++) /* output every 1 ms: the angles stay on their branch (test_iftomm.c) */
    if (tu_advance(&r, 1e-3 * k)) break;
  double worst = 0;
  for (int i = 0; i < 7; i++) {
    snprintf(c, sizeof c, "%s.q", joint[i]);
    double v = tu_get(&r, c), rel = fabs(v - ref[i]) / fabs(ref[i]);
    worst = fmax(worst, rel);
    CHECK(rel < 1e-7, "%s(0.03) = %.16g vs %.16g (rel. error %.3g)", joint[i], v, ref[i], rel);
  }
  ks_sim_stats st;
  ks_sim_get_stats(r.sim, &st);
  printf("andrews joint path t=0.03: scd %.2f, %ld steps, %ld Newton iterations, %ld convergence failures\n",
         -log10(worst), st.steps, st.newton_iters, st.newton_fails);
  tu_close(&r);
}

/* The loop scenes through both paths. */
static void case_compare(const char *dir) {
  static const char *names[] = {"four_bar.json", "slider_crank.json", "iftomm_andrews.json", "iftomm_bricard.json",
                                "rhombic_linkage.json"};
  char path[4096];
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
    scene_path(path, sizeof path, dir, names[i]);
    both(names[i], path, 1);
  }
  both("distance loops", distance_json, 0);
}

/* Every scene file and the generators through both paths. */
static void case_scenes(const char *dir) {
  DIR *d = opendir(dir);
  CHECK(d != NULL, "cannot open %s", dir);
  if (!d) return;
  struct dirent *e;
  int n = 0;
  while ((e = readdir(d))) {
    size_t len = strlen(e->d_name);
    if (len < 6 || strcmp(e->d_name + len - 5, ".json")) continue;
    char path[4096];
    scene_path(path, sizeof path, dir, e->d_name);
    tu_run r;
    ks_sim_options o = tu_options(1e-6, 1e-8);
    if (tu_open(&r, path, 1, &o)) continue;
    char why[256];
    int ok = ks_joint_engine_supports(r.model, why, sizeof why);
    tu_close(&r);
    n++;
    if (!ok) { /* particles: the joint path declines them (issue #6 phase 2 note) */
      printf("%s: joint path declines: %s\n", e->d_name, why);
      CHECK(strstr(why, "is a particle") != NULL, "%s declined for \"%s\"", e->d_name, why);
      continue;
    }
    double rm = maximal_rtol(path, 1);
    same_states(e->d_name, path, 1, 1e-8);
    compare(e->d_name, path, 1, 0, 1e-9, rm, traj_tol(e->d_name, rm));
  }
  closedir(d);
  CHECK(n >= 8, "only %d scenes in %s", n, dir);
  struct { const char *kind; long a, b; } gens[] = {{"chain", 4, 0}, {"tree", 3, 2}, {"rope", 4, 0},
                                                    {"fourbars", 3, 0}, {"ladder", 2, 0}};
  for (size_t i = 0; i < sizeof gens / sizeof gens[0]; i++) {
    char *text = tu_gen_text(gens[i].kind, gens[i].a, gens[i].b), label[64];
    CHECK(text != NULL, "gen %s", gens[i].kind);
    if (!text) continue;
    snprintf(label, sizeof label, "gen %s %ld", gens[i].kind, gens[i].a);
    double rm = maximal_rtol(text, 0);
    same_states(label, text, 0, 1e-8);
    compare(label, text, 0, 0, 1e-9, rm, 1000 * rm);
    free(text);
  }
}

/* q ⊕ ε K u: coordinates moved along the speeds (quaternions by ½ p ⊗ (0, ω) ε). */
static void q_step(const ks_jtree *T, const double *q, const double *u, double eps, double *out) {
  ks_jtree_qdot(T, q, u, out);
  for (int k = 0; k < T->nq; k++) out[k] = q[k] + eps * out[k];
}

/* Row velocities at (q, u) by the tree and loop stages. */
static void row_vel(ks_jtree *T, ks_jloops *L, const double *q, const double *u, double *vel) {
  ks_jtree_positions(T, q);
  ks_jloops_rows(L);
  ks_jtree_velocities(T, q, u);
  ks_jloops_velocity(L, vel);
}

/* Finite-difference checks of the loop blocks on one scene. */
static void jacobian_one(const char *label, const char *text_or_path, int is_path) {
  tu_run r;
  ks_sim_options o = tu_options(1e-6, 1e-8);
  if (tu_open(&r, text_or_path, is_path, &o)) return;
  const ks_model *m = r.model;
  ks_jtree T;
  ks_jloops L;
  if (ks_jtree_init(&T, m) || ks_jloops_init(&L, &T)) {
    CHECK(0, "%s: init", label);
    tu_close(&r);
    return;
  }
  int nq = T.nq, nu = T.nu, nc = L.nc;
  double *q = calloc((size_t)nq, sizeof(double)), *qa = calloc((size_t)nq, sizeof(double));
  double *qb = calloc((size_t)nq, sizeof(double)), *u = calloc((size_t)nu, sizeof(double));
  double *ud = calloc((size_t)nu, sizeof(double)), *ua = calloc((size_t)nu, sizeof(double));
  double *ub = calloc((size_t)nu, sizeof(double)), *tau = calloc((size_t)nu, sizeof(double));
  double *tau2 = calloc((size_t)nu, sizeof(double)), *v0 = calloc((size_t)nc, sizeof(double));
  double *va = calloc((size_t)nc, sizeof(double)), *vb = calloc((size_t)nc, sizeof(double));
  double *pa = calloc((size_t)nc, sizeof(double)), *pb = calloc((size_t)nc, sizeof(double));
  double *cc = calloc((size_t)nc, sizeof(double)), *acc = calloc((size_t)nc, sizeof(double));
  unsigned long long seed = 12345;
  double e_vel = 0, e_dense = 0, e_gen = 0, e_acc = 0;
  for (int trial = 0; trial < 3; trial++) {
    for (int i = 0; i < T.n; i++) { /* the initial tree coordinates, moved off the constraints */
      int j = T.node_joint[i], b = T.node_body[i];
      double *qi = q + T.node_qadr[i];
      if (j < 0) memcpy(qi, m->q0 + m->body_qadr[b], sizeof(double) * (size_t)T.node_nq[i]);
      else if (T.node_nq[i] > 0) ks_joint_state(m, j, m->q0, m->v0, m->scene->joints[j].q0, qi, NULL);
      for (int k = 0; k < T.node_nq[i]; k++) qi[k] += 0.1 * tu_lcg(&seed);
      if (T.node_quat[i] >= 0) {
        double *p = qi + T.node_nlin[i], s = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]);
        for (int a = 0; a < 4; a++) p[a] /= s;
      }
    }
    for (int k = 0; k < nu; k++) {
      u[k] = tu_lcg(&seed);
      ud[k] = tu_lcg(&seed);
    }
    for (int k = 0; k < nc; k++) cc[k] = tu_lcg(&seed);
    const double h = 1e-5;
    row_vel(&T, &L, q, u, v0);
    q_step(&T, q, u, h, qa);
    q_step(&T, q, u, -h, qb);
    ks_jtree_positions(&T, qa);
    ks_jloops_rows(&L);
    memcpy(pa, L.phi, sizeof(double) * (size_t)nc);
    ks_jtree_positions(&T, qb);
    ks_jloops_rows(&L);
    memcpy(pb, L.phi, sizeof(double) * (size_t)nc);
    double sv = 1e-300;
    for (int k = 0; k < nc; k++) sv = fmax(sv, fabs(v0[k]));
    for (int k = 0; k < nc; k++) e_vel = fmax(e_vel, fabs((pa[k] - pb[k]) / (2 * h) - v0[k]) / sv);
    /* dense J_c (at the factorisation) and the O(N) J_cᵀ c */
    ks_jtree_positions(&T, q);
    ks_jtree_factor(&T);
    ks_jloops_rows(&L);
    ks_jloops_jacobian(&L);
    for (int k = 0; k < nc; k++) {
      double s = 0;
      for (int i = 0; i < nu; i++) s += L.Jc[(size_t)k * nu + i] * u[i];
      e_dense = fmax(e_dense, fabs(s - v0[k]) / sv);
    }
    memset(tau, 0, sizeof(double) * (size_t)nu);
    ks_jloops_gen_force(&L, cc, tau);
    double st = 1e-300;
    for (int i = 0; i < nu; i++) {
      double s = 0;
      for (int k = 0; k < nc; k++) s += L.Jc[(size_t)k * nu + i] * cc[k];
      tau2[i] = s;
      st = fmax(st, fabs(s));
    }
    for (int i = 0; i < nu; i++) e_gen = fmax(e_gen, fabs(tau[i] - tau2[i]) / st);
    /* row accelerations against d/dt (J_c u) along (K u, u̇) */
    ks_jtree_positions(&T, q);
    ks_jtree_velocities(&T, q, u);
    ks_jtree_applied(&T, 0);
    ks_jtree_inverse_dynamics(&T, q, u, ud, tau);
    ks_jloops_accel(&L, acc);
    for (int k = 0; k < nu; k++) {
      ua[k] = u[k] + h * ud[k];
      ub[k] = u[k] - h * ud[k];
    }
    row_vel(&T, &L, qa, ua, va);
    row_vel(&T, &L, qb, ub, vb);
    double sa = 1e-300;
    for (int k = 0; k < nc; k++) sa = fmax(sa, fabs(acc[k]));
    for (int k = 0; k < nc; k++) e_acc = fmax(e_acc, fabs((va[k] - vb[k]) / (2 * h) - acc[k]) / sa);
  }
  printf("%s: %d closure rows; relative errors: J_c u vs dphi/dt %.2e, dense J_c %.2e, J_c^T c %.2e, "
         "row accelerations %.2e\n", label, nc, e_vel, e_dense, e_gen, e_acc);
  CHECK(nc > 0, "%s: no closure rows", label);
  CHECK(e_vel < 1e-6 && e_dense < 1e-6 && e_gen < 1e-6 && e_acc < 1e-6, "%s: FD check failed", label);
  free(q); free(qa); free(qb); free(u); free(ud); free(ua); free(ub); free(tau); free(tau2);
  free(v0); free(va); free(vb); free(pa); free(pb); free(cc); free(acc);
  ks_jloops_free(&L);
  ks_jtree_free(&T);
  tu_close(&r);
}

/* The FD checks on three scenes. */
static void case_jacobian(const char *dir) {
  char path[4096];
  scene_path(path, sizeof path, dir, "rhombic_linkage.json");
  jacobian_one("rhombic", path, 1);
  scene_path(path, sizeof path, dir, "iftomm_bricard.json");
  jacobian_one("bricard", path, 1);
  jacobian_one("distance loops", distance_json, 0);
  scene_path(path, sizeof path, dir, "iftomm_simple_pendulum.json");
  jacobian_one("particle on two distance links", path, 1);
}

/* IDA counters and end state of one joint-path run with Newton mode mode. */
static int newton_run(const ks_model *m, int mode, double rtol, ks_sim_stats *st, double *y_end, int ny) {
  ks_sim_options o = tu_options(rtol, rtol * 1e-2);
  double t_end = m->scene->has_t_end && m->scene->t_end < 1.0 ? m->scene->t_end : 1.0;
  o.t_stop = t_end;
  tu_joint je;
  ks_error err = {0};
  if (tu_joint_create(&je, m, &o, mode, &err) || tu_joint_advance(&je, t_end, &err)) {
    CHECK(0, "newton mode %d: %s", mode, err.text);
    tu_joint_free(&je);
    return -1;
  }
  tu_joint_stats(&je, st);
  double *row = calloc((size_t)ny, sizeof(double));
  tu_joint_row(&je, o.reactions, row, &err);
  memcpy(y_end, row, sizeof(double) * (size_t)ny);
  free(row);
  tu_joint_free(&je);
  return 0;
}

/* The O(N) Newton matrix against the exact dense one on the loop scenes. */
static void case_newton(const char *dir) {
  static const char *names[] = {"rhombic_linkage.json", "four_bar.json", "slider_crank.json", "iftomm_andrews.json",
                                "iftomm_bricard.json"};
  const double rtol = 1e-8;
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
    char path[4096];
    scene_path(path, sizeof path, dir, names[i]);
    tu_run r;
    ks_sim_options o = tu_options(rtol, rtol * 1e-2);
    o.formulation = KS_FORMULATION_JOINT;
    if (tu_open(&r, path, 1, &o)) continue;
    int ny = r.ncol;
    double *a = calloc((size_t)ny, sizeof(double)), *b = calloc((size_t)ny, sizeof(double));
    ks_sim_stats s1, s2;
    if (!newton_run(r.model, KS_JNEWTON_RECURSIVE, rtol, &s1, a, ny) &&
        !newton_run(r.model, KS_JNEWTON_DENSE_FD, rtol, &s2, b, ny)) {
      double e = 0, sc = 1;
      for (int c = 1; c < ny; c++) {
        const char *nm = ks_sim_column_name(r.sim, c), *dot = strrchr(nm, '.');
        if (!dot || (dot[1] != 'q' && dot[1] != 'u')) continue;
        sc = fmax(sc, fabs(b[c]));
        e = fmax(e, fabs(a[c] - b[c]));
      }
      printf("newton %s: O(N) steps %ld, iterations %ld, conv. failures %ld, error-test failures %ld; exact dense FD "
             "steps %ld, iterations %ld, conv. failures %ld, error-test failures %ld; end q/u differ %.2e\n",
             names[i], s1.steps, s1.newton_iters, s1.newton_fails, s1.error_test_fails, s2.steps, s2.newton_iters,
             s2.newton_fails, s2.error_test_fails, e / sc);
      CHECK(s1.steps <= 1.2 * s2.steps + 5, "%s: %ld steps against %ld", names[i], s1.steps, s2.steps);
      CHECK(e / sc <= 1000 * rtol, "%s: end states differ by %.3g", names[i], e / sc);
    }
    free(a);
    free(b);
    tu_close(&r);
  }
}

/* The N-four-bar's 1-DOF equation (bench_precision.c): α̈ for crank angle α. */
static double fourbars_acc(int n, double a) {
  return -9.81 * cos(a) * ((n + 1) / 2.0 + n) / ((n + 1) / 3.0 + n);
}

/* gen fourbars --n 8 through its singular configurations at rtol 1e-11. */
static void case_singular(const char *dir) {
  (void)dir;
  const int n = 8;
  char *text = tu_gen_text("fourbars", n, 0);
  CHECK(text != NULL, "gen fourbars");
  if (!text) return;
  tu_run r;
  ks_sim_options o = tu_options(1e-11, 1e-13);
  o.formulation = KS_FORMULATION_JOINT;
  o.t_stop = 1.5;
  int rc = tu_open(&r, text, 0, &o);
  free(text);
  if (rc) return;
  double y[2] = {1.5707963267948966, -1.0}, h = 1e-4, worst = 0;
  int done = 1;
  for (int k = 0; k <= 150; k++) {
    if (k > 0) {
      for (int s = 0; s < 100; s++) { /* RK4 of the 1-DOF equation */
        double k1[2] = {y[1], fourbars_acc(n, y[0])};
        double k2[2] = {y[1] + 0.5 * h * k1[1], fourbars_acc(n, y[0] + 0.5 * h * k1[0])};
        double k3[2] = {y[1] + 0.5 * h * k2[1], fourbars_acc(n, y[0] + 0.5 * h * k2[0])};
        double k4[2] = {y[1] + h * k3[1], fourbars_acc(n, y[0] + h * k3[0])};
        for (int i = 0; i < 2; i++) y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
      }
      if (tu_advance(&r, k * DT)) {
        done = 0;
        break;
      }
    }
    worst = fmax(worst, fmax(fabs(tu_get(&r, "ground0.q") - y[0]), fabs(tu_get(&r, "ground8.q") - y[0])));
  }
  ks_sim_stats st;
  ks_sim_get_stats(r.sim, &st);
  printf("fourbars 8 joint path, rtol 1e-11, [0, 1.5] s: %s, max |crank - 1-DOF reference| %.3g rad; %ld steps, "
         "%ld Newton failures, %ld error-test failures, %ld tolerance relaxations; closure |phi| %.3g, |J u| %.3g\n",
         done ? "completed" : "FAILED", worst, st.steps, st.newton_fails, st.error_test_fails, st.tolerance_relaxations,
         st.max_position_violation, st.max_velocity_violation);
  CHECK(done, "the run through the flat configurations failed");
  CHECK(st.formulation == KS_FORMULATION_JOINT, "ran on %d", st.formulation);
  CHECK(worst < 1e-7, "crank error %.3g rad", worst);
  CHECK(st.max_position_violation < 1e-10 && st.max_velocity_violation < 1e-8, "violations %.3g %.3g",
        st.max_position_violation, st.max_velocity_violation);
  tu_close(&r);
}

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: test_joint_loops rhombic|andrews|compare|scenes|jacobian|newton|singular SCENE_DIR\n");
    return 2;
  }
  const char *c = argv[1], *dir = argv[2];
  if (!strcmp(c, "rhombic")) case_rhombic(dir);
  else if (!strcmp(c, "andrews")) case_andrews(dir);
  else if (!strcmp(c, "compare")) case_compare(dir);
  else if (!strcmp(c, "scenes")) case_scenes(dir);
  else if (!strcmp(c, "jacobian")) case_jacobian(dir);
  else if (!strcmp(c, "newton")) case_newton(dir);
  else if (!strcmp(c, "singular")) case_singular(dir);
  else {
    fprintf(stderr, "unknown case %s\n", c);
    return 2;
  }
  return tu_result(argv[1]);
}
