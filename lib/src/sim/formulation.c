/* Which engine `--formulation auto` and which integrator `--integrator auto`
 * take for a model, and the names of both. */
#include <math.h>
#include <stdio.h>

#include "engine/joint/joint_engine.h"
#include "kanesim/sim.h"
#include "model/structure.h"

/* Most active loop-closure rows for which auto takes the joint path. Its cost per
 * Newton refresh grows as nc solves of O(N) plus dense nc x nu products (nc² N),
 * the maximal path's stays linear. Measured with bench_joint_loops --scale (rtol
 * 1e-6, 0.5 s, CPU time, medians of 3), joint against maximal:
 *   maximal path in 3-D coordinates (before planar mode): gen ladder nc = 20:
 *   0.038 s against 0.50 s, nc = 60: 0.41 s both, nc = 200: 9.4 against 2.2 s; gen
 *   fourbars nc = 20: 0.0084 against 0.094 s, nc = 60: 0.083 against 0.066 s:
 *   crossover ~60, so 40 for scenes the maximal path runs in 3-D;
 *   planar scenes (the maximal path's planar mode, three coordinates per body):
 *   ladder nc = 20: 0.0110 against 0.0167 s, nc = 60: 0.130 against 0.060 s;
 *   fourbars nc = 20: 0.0019 against 0.0047 s, nc = 60: 0.018 against 0.015 s:
 *   crossover ~30 (ladder) to ~50 (fourbars), so 24 there. */
#define KS_AUTO_MAX_CLOSURE_ROWS 40
#define KS_AUTO_MAX_CLOSURE_ROWS_PLANAR 24

/* "auto", "maximal", "joint", "reduced". */
const char *ks_formulation_name(int f) {
  return f == KS_FORMULATION_JOINT     ? "joint"
         : f == KS_FORMULATION_MAXIMAL ? "maximal"
         : f == KS_FORMULATION_REDUCED ? "reduced"
                                       : "auto";
}

/* Most open closure rows (joint_elim.h's width) for which auto takes the
 * reduced formulation: its factorisation costs ~w³ a node; the generators'
 * trees have 4 (ladder, fourbars) and 6 (ropeladder). */
#define KS_AUTO_MAX_ELIM_WIDTH 24

/* The formulation auto picks (measured, whole runs of stat.wall_s at rtol 1e-6,
 * 0.05 s or 2 s, one run each beside other work):
 *  - trees: the joint path (two states per degree of freedom);
 *  - loop closures on a spanning tree of small elimination width: the reduced
 *    formulation — the joint path's own iterates, its closure solves in O(N)
 *    (joint_elim.h): gen ladder --n 6 / 12 / 20 over 2 s 0.011 / 0.028 / 0.046 s
 *    against the dense joint path's 0.012 / 0.042 / 0.115 s and the maximal
 *    path's 0.067 / 0.259 / 0.185 s; --n 10^4 over 0.05 s 2.5 s against the
 *    maximal path's 8.6 s; gen fourbars --n 10^4 0.75 against 2.0 s;
 *    in 3-D too since M(q) is refactored at every Newton iteration (09a14ac):
 *    gen ropeladder --n 3333 over 0.05 s 55 steps, 3.1 s, 139 MB against the
 *    maximal path's 83 steps, 18.9 s, 483 MB (--n 1000 at rtol 1e-4 / 1e-8:
 *    0.64 / 0.56 s against 4.5 / 5.3 s);
 *  - a wide tree (elimination width above KS_AUTO_MAX_ELIM_WIDTH): the joint
 *    path's dense closures up to the caps below, else the maximal path. */
int ks_formulation_choose(const ks_model *m, char *why, int nwhy) {
  if (!m->joint_path && !ks_model_reduced_path(m, why, (size_t)nwhy)) {
    char w[192];
    snprintf(w, sizeof w, "%s", why);
    snprintf(why, (size_t)nwhy, "joint-coordinate path declines: %s", w);
    return KS_FORMULATION_MAXIMAL;
  }
  int nc = m->nclosure_row;
  if (nc == 0) {
    snprintf(why, (size_t)nwhy, "the joint-coordinate path applies (no loop closures)");
    return KS_FORMULATION_JOINT;
  }
  int planar = m->planar, width = ks_joint_engine_elim_width(m);
  if (width >= 0 && width <= KS_AUTO_MAX_ELIM_WIDTH) {
    snprintf(why, (size_t)nwhy,
             "%d loop-closure rows eliminated where they close (at most %d open at a node of the spanning tree): "
             "the joint path's iterates in O(N)", nc, width);
    return KS_FORMULATION_REDUCED;
  }
  int cap = planar ? KS_AUTO_MAX_CLOSURE_ROWS_PLANAR : KS_AUTO_MAX_CLOSURE_ROWS;
  if (nc > cap || !m->joint_path) {
    snprintf(why, (size_t)nwhy, "%d loop-closure rows, %d open at once on the spanning tree: the maximal path (the "
             "joint path's dense closure solves cost more above %d%s)", nc, width, cap, planar ? " in planar mode" : "");
    return KS_FORMULATION_MAXIMAL;
  }
  snprintf(why, (size_t)nwhy,
           "the joint-coordinate path applies (%d loop-closure rows <= %d: tree coordinates plus closure rows; %d "
           "open at once on the spanning tree)", nc, cap, width);
  return KS_FORMULATION_JOINT;
}

/* "auto", "bdf", "erk". */
const char *ks_integrator_name(int i) {
  return i == KS_INTEGRATOR_BDF ? "bdf" : i == KS_INTEGRATOR_ERK ? "erk" : "auto";
}

/* The explicit methods' stability limit on the negative real axis, in units
 * of 1/ω_max: 3.31 for Dormand–Prince 5(4), the default table at rtol >= 1e-8
 * (ks_erk_real_stability: 3.306; Verner 6(5) 4.064, Fehlberg 8(7) 5.007). */
#define KS_ERK_STABILITY 3.3

/* The slowest rate at which the motion asks for accuracy: the pendulum rate
 * sqrt(|g| / L) of the length scale L and the initial angular rates and
 * speeds over L; 0 for a scene at rest without gravity. */
static double motion_rate(const ks_model *m) {
  double L = m->length_scale > 0 ? m->length_scale : 1, g = 0, w = 0;
  for (int a = 0; a < 3; a++) g += m->gravity[a] * m->gravity[a];
  w = sqrt(sqrt(g) / L);
  for (int b = 0; b < m->nbody; b++) {
    const double *v = m->v0 + m->body_vadr[b];
    w = fmax(w, sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) / L);
    if (!m->body_particle[b]) w = fmax(w, sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5]));
  }
  return w;
}

/* The integrator auto picks. Explicit only on the joint-coordinate path and
 * only when its stability bound does not set the step: the step accuracy needs
 * is estimated as h_acc = rtol^(1/5) / ω_m (DP5's error estimate is O(h⁵) per
 * step; ω_m the motion's rate, motion_rate, capped at the run's length),
 * against the explicit stability limit h_stab = 3.3 / ω_max of the fastest
 * spring-damper mode (ks_joint_engine_fast_rate); bdf when h_stab < h_acc.
 * Calibration: gen chain --n 100 at rtol 1e-6 gives h_acc = 0.014 s (DP5's
 * mean step measured 4.9e-3 s, 203 steps in 1 s: accuracy sets it, nothing is
 * stiff); with the spring to ground of issue 16 (k = 1e6, c = 1e4, rest length
 * 0) ω_max = 3.45e4 1/s (the overdamped mode c/m_eff), h_stab 9.6e-5 s, 146 x
 * below h_acc; forced to erk it takes 2421 steps against BDF's 4932 but 15253
 * right-hand sides, 1.4x BDF's time. The flyball governor (4.8e3 1/s) and the
 * stiff-spring stress scene (6.3e4 1/s) stay on bdf too. Not in the estimate:
 * the stiffness of gravity's tension in a long hanging chain (zero at the
 * horizontal start): gen chain --n 1000 is stability-limited on DP5 (101
 * steps at rtol 1e-2) though explicit still. Loop closures add no stiffness (the explicit
 * path enforces them at the acceleration level and projects), but auto leaves
 * scenes with closures on bdf: through the singular configurations of gen
 * fourbars --n 8 (rtol 1e-11, 1.5 s) the explicit run left the 1-DOF branch
 * (crank 5.75 rad off) where BDF stays within 1e-7. */
/* Why auto keeps a scene the explicit integrator could take on bdf: measured
 * on gen chain --n 1000 / 10^4, whole process at the fastest rtol with tip
 * error <= 1e-6 (bench/results/erk.md), erk was 1.3x / 1.19x slower than bdf
 * (DP5 takes 3.4-3.7x fewer steps but 7 right-hand sides a step at 0.2 us a
 * rod each, bdf one residual and one articulated solve a step at 0.3 us a
 * rod), and on gen chain --n 100 at the default rtol 1e-6 0.027 s against
 * 0.016 s. Until the explicit path is faster, auto runs bdf everywhere and
 * says whether the scene is stiff. */
#define KS_AUTO_BDF_FASTER "bdf: the explicit path is not faster yet (gen chain 10^3 / 10^4: 1.3x / 1.19x " \
                           "slower at equal error); erk by --integrator erk"

int ks_integrator_choose(const ks_model *m, const ks_sim_options *o, char *why, int nwhy) {
  ks_sim_options d;
  if (!o) {
    ks_sim_options_default(&d);
    o = &d;
  }
  char fwhy[256];
  int form = o->formulation == KS_FORMULATION_AUTO ? ks_formulation_choose(m, fwhy, sizeof fwhy) : o->formulation;
  if ((form != KS_FORMULATION_JOINT && form != KS_FORMULATION_REDUCED) || !m->joint_path) {
    snprintf(why, (size_t)nwhy, "the explicit integrator runs on the joint-coordinate path only (formulation %s)",
             ks_formulation_name(form == KS_FORMULATION_AUTO ? KS_FORMULATION_MAXIMAL : form));
    return KS_INTEGRATOR_BDF;
  }
  if (m->nclosure_row > 0) {
    snprintf(why, (size_t)nwhy, "%d loop-closure rows: the explicit path's projection does not pass singular "
             "configurations of the loops yet (erk by --integrator erk)", m->nclosure_row);
    return KS_INTEGRATOR_BDF;
  }
  double omega = 0;
  int force = -1;
  if (ks_joint_engine_fast_rate(m, &omega, &force)) {
    snprintf(why, (size_t)nwhy, "no stiffness estimate (singular joint-space inertia at the start)");
    return KS_INTEGRATOR_BDF;
  }
  double span = o->t_stop > 0 ? o->t_stop : 1.0, wm = motion_rate(m);
  double h_acc = wm > 0 ? fmin(span, pow(o->rtol, 0.2) / wm) : span;
  if (force < 0) {
    snprintf(why, (size_t)nwhy, "not stiff: no springs or dampers (accuracy sets the step, ~%.2g s at rtol %g); %s",
             h_acc, o->rtol, KS_AUTO_BDF_FASTER);
    return KS_INTEGRATOR_BDF;
  }
  double h_stab = omega > 0 ? KS_ERK_STABILITY / omega : INFINITY;
  const char *b1 = m->force_body[2 * force] >= 0 ? m->scene->bodies[m->force_body[2 * force]].name : "ground";
  const char *b2 = m->force_body[2 * force + 1] >= 0 ? m->scene->bodies[m->force_body[2 * force + 1]].name : "ground";
  int erk = h_stab >= h_acc;
  snprintf(why, (size_t)nwhy,
           "%s: fastest spring-damper mode %.3g 1/s (%s-%s), explicit stability step 3.3/omega_max = %.2g s %s the "
           "accuracy step ~%.2g s at rtol %g%s%s", erk ? "not stiff" : "stiff", omega, b1, b2, h_stab,
           erk ? ">=" : "<", h_acc, o->rtol, erk ? "; " : "", erk ? KS_AUTO_BDF_FASTER : "");
  return KS_INTEGRATOR_BDF;
}
