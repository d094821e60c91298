/* A joint's load on its child (joint_load.h). */
#include "model/joint_load.h"

#include "base/spatial.h"
#include "model/kinematics.h"

/* Move the resultant to the child frame's origin and sign it. */
void ks_joint_load_at_child(const ks_model *m, int j, const double *xpos, const double *xmat, const double f[3],
                            double mw[3], double F[3], double M[3]) {
  int a = m->joint_parent[j], b = m->joint_child[j];
  int side = b >= 0 ? 1 : 0, body = side ? b : a;
  double pC[3], FC[9], arm[3], t[3];
  ks_joint_frame(m, j, 1, xpos, xmat, pC, FC);
  const double zero[3] = {0, 0, 0};
  ks_vec3_sub(arm, body >= 0 ? xpos + 3 * body : zero, pC);
  ks_vec3_cross(t, arm, f);
  ks_vec3_add(mw, mw, t);
  double sign = side ? 1.0 : -1.0; /* child is the ground: the opposite of the load on the parent */
  ks_vec3_scale(F, f, sign);
  ks_vec3_scale(M, mw, sign);
}
