/* Which engine `--formulation auto` takes for a model, and the names of the
 * formulations. */
#include <stdio.h>

#include "kanesim/sim.h"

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

/* "auto", "maximal", "joint". */
const char *ks_formulation_name(int f) {
  return f == KS_FORMULATION_JOINT ? "joint" : f == KS_FORMULATION_MAXIMAL ? "maximal" : "auto";
}

/* The formulation auto picks: the joint-coordinate path wherever it applies and
 * has at most KS_AUTO_MAX_CLOSURE_ROWS (planar: _PLANAR) closure rows (trees: two
 * states per degree of freedom instead of ~24 unknowns per body; small loops:
 * faster measured on the rhombic linkage, the four-bars and ladders up to 20
 * rows), the maximal path otherwise. */
int ks_formulation_choose(const ks_model *m, char *why, int nwhy) {
  if (!m->joint_path) {
    snprintf(why, (size_t)nwhy, "joint-coordinate path declines: %s", m->joint_path_why);
    return KS_FORMULATION_MAXIMAL;
  }
  int nc = m->nclosure_row;
  if (nc == 0) {
    snprintf(why, (size_t)nwhy, "the joint-coordinate path applies (no loop closures)");
    return KS_FORMULATION_JOINT;
  }
  int planar = m->planar;
  int cap = planar ? KS_AUTO_MAX_CLOSURE_ROWS_PLANAR : KS_AUTO_MAX_CLOSURE_ROWS;
  if (nc > cap) {
    snprintf(why, (size_t)nwhy,
             "%d loop-closure rows: above %d the joint path's dense closure solves cost more than the maximal "
             "path%s (measured crossover ~%d)", nc, cap, planar ? " in planar mode" : "", planar ? 30 : 60);
    return KS_FORMULATION_MAXIMAL;
  }
  snprintf(why, (size_t)nwhy,
           "the joint-coordinate path applies (%d loop-closure rows <= %d: tree coordinates plus closure rows)", nc,
           cap);
  return KS_FORMULATION_JOINT;
}
