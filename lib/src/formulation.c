/* Which engine `--formulation auto` takes for a model, and the names of the
 * formulations. */
#include <stdio.h>

#include "kanesim/sim.h"
#include "joint_engine.h"

/* "auto", "maximal", "joint". */
const char *ks_formulation_name(int f) {
  return f == KS_FORMULATION_JOINT ? "joint" : f == KS_FORMULATION_MAXIMAL ? "maximal" : "auto";
}

/* The formulation auto picks: the joint-coordinate path wherever it applies
 * (trees: two states per degree of freedom instead of ~24 unknowns per body),
 * the maximal path otherwise. */
int ks_formulation_choose(const ks_model *m, char *why, int nwhy) {
  char reason[160];
  if (ks_joint_engine_supports(m, reason, sizeof reason)) {
    snprintf(why, (size_t)nwhy, "the joint-coordinate path applies (no loop closures)");
    return KS_FORMULATION_JOINT;
  }
  snprintf(why, (size_t)nwhy, "joint-coordinate path declines: %s", reason);
  return KS_FORMULATION_MAXIMAL;
}
