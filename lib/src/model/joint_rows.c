/* Constraint rows of the joint types: layout, values and Jacobians. */
#include "model/joint_rows.h"

#include <string.h>

#include "model/kinematics.h"
#include "base/spatial.h"

/* Row layout of a joint type: one row per load component the type carries,
 * in component order. A component's row is the same in every type: fx, fy, fz
 * keep the frame origins together along the parent frame's x, y, z; mx, my, mz
 * keep the parent's z normal to the child's y, the parent's z normal to the
 * child's x, the parent's x normal to the child's y. */
void ks_joint_row_layout(int type, int *kind, int (*ax)[2], int *comp) {
  enum { FX = 1 << KS_COMP_FX, FY = 1 << KS_COMP_FY, FZ = 1 << KS_COMP_FZ,
         MX = 1 << KS_COMP_MX, MY = 1 << KS_COMP_MY, MZ = 1 << KS_COMP_MZ };
  static const int axes[6][2] = {{0, 0}, {1, 0}, {2, 0}, {2, 1}, {2, 0}, {0, 1}}; /* by component */
  int carried;
  switch (type) {
    case KS_JOINT_REVOLUTE: carried = FX | FY | FZ | MX | MY; break;
    case KS_JOINT_PRISMATIC: carried = FX | FY | MX | MY | MZ; break;
    case KS_JOINT_SPHERICAL: carried = FX | FY | FZ; break;
    case KS_JOINT_UNIVERSAL: carried = FX | FY | FZ | MY; break;
    case KS_JOINT_CYLINDRICAL: carried = FX | FY | MX | MY; break;
    case KS_JOINT_PLANAR: carried = FZ | MX | MY; break;
    case KS_JOINT_FIXED: carried = FX | FY | FZ | MX | MY | MZ; break;
    case KS_JOINT_DISTANCE: /* one row, the link's length (its load labelled fx) */
      kind[0] = KS_ROW_DISTANCE;
      ax[0][0] = ax[0][1] = 0;
      comp[0] = KS_COMP_FX;
      return;
    default: return; /* free: no rows */
  }
  int n = 0;
  for (int c = KS_COMP_FX; c <= KS_COMP_MZ; c++) {
    if (!(carried & 1 << c)) continue;
    kind[n] = c < KS_COMP_MX ? KS_ROW_TRANSLATION : KS_ROW_ANGULAR;
    ax[n][0] = axes[c][0];
    ax[n][1] = axes[c][1];
    comp[n++] = c;
  }
}

/* Column i of a row-major 3x3 matrix. */
static void column(double c[3], const double F[9], int i) {
  c[0] = F[i]; c[1] = F[3 + i]; c[2] = F[6 + i];
}

/* Store the world-axes coefficients (lin, ang) of body b as v/omega-body coefficients. */
static void store(const ks_model *m, int b, const double *xmat, const double lin[3],
                  const double ang[3], double J[6]) {
  memset(J, 0, 6 * sizeof(double));
  if (b < 0) return;
  memcpy(J, lin, 3 * sizeof(double));
  if (!m->body_particle[b]) ks_mat3_tmulvec(J + 3, xmat + 9 * b, ang);
}

/* Value and velocity Jacobian of row r. */
void ks_row_eval(const ks_model *m, int r, const double *xpos, const double *xmat, double *phi,
                 double Jp[6], double Jc[6]) {
  int j = m->row_joint[r];
  int a = m->joint_parent[j], b = m->joint_child[j];
  double pP[3], FP[9], pC[3], FC[9], d[3];
  ks_joint_frame(m, j, 0, xpos, xmat, pP, FP);
  ks_joint_frame(m, j, 1, xpos, xmat, pC, FC);
  ks_vec3_sub(d, pC, pP);
  const double zero3[3] = {0, 0, 0};
  const double *ra = a >= 0 ? xpos + 3 * a : zero3;
  const double *rb = b >= 0 ? xpos + 3 * b : zero3;
  double linp[3], angp[3], linc[3], angc[3], t[3];
  switch (m->row_kind[r]) {
    case KS_ROW_TRANSLATION: {
      double e[3];
      column(e, FP, m->row_axis[2 * r]);
      *phi = ks_vec3_dot(d, e);
      memcpy(linc, e, sizeof e);
      ks_vec3_sub(t, pC, rb);
      ks_vec3_cross(angc, t, e);
      ks_vec3_scale(linp, e, -1);
      ks_vec3_sub(t, pC, ra);
      ks_vec3_cross(angp, e, t);
      break;
    }
    case KS_ROW_ANGULAR: {
      double e[3], f[3];
      column(e, FP, m->row_axis[2 * r]);
      column(f, FC, m->row_axis[2 * r + 1]);
      *phi = ks_vec3_dot(e, f);
      linc[0] = linc[1] = linc[2] = 0;
      linp[0] = linp[1] = linp[2] = 0;
      ks_vec3_cross(angc, f, e);
      ks_vec3_cross(angp, e, f);
      break;
    }
    default: { /* distance */
      double L = m->joint_length[j];
      *phi = (ks_vec3_dot(d, d) - L * L) / (2 * L);
      ks_vec3_scale(linc, d, 1 / L);
      ks_vec3_sub(t, pC, rb);
      ks_vec3_cross(angc, t, linc);
      ks_vec3_scale(linp, d, -1 / L);
      ks_vec3_sub(t, pP, ra);
      ks_vec3_cross(angp, t, linp);
      break;
    }
  }
  store(m, a, xmat, linp, angp, Jp);
  store(m, b, xmat, linc, angc, Jc);
}
