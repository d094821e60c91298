/* Recursions of the joint-coordinate engine on the spanning tree: outward
 * kinematics, inward inverse dynamics (Kane's equations as one Newton–Euler
 * sweep), articulated-body factorisation of M(q) and its O(N) solves. */
#include "engine/joint/joint_tree.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "model/kinematics.h"
#include "model/maximal.h"
#include "base/spatial.h"

/* ------------------------------------------------------------ small math */

static inline void v3_cross(double r[3], const double a[3], const double b[3]) {
  double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2], z = a[0] * b[1] - a[1] * b[0];
  r[0] = x; r[1] = y; r[2] = z;
}

/* r += a x b */
static inline void v3_cross_add(double r[3], const double a[3], const double b[3]) {
  r[0] += a[1] * b[2] - a[2] * b[1];
  r[1] += a[2] * b[0] - a[0] * b[2];
  r[2] += a[0] * b[1] - a[1] * b[0];
}

static inline double v3_dot(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* r = M a (row-major 3x3) */
static inline void m3_mulv(double r[3], const double M[9], const double a[3]) {
  double x = M[0] * a[0] + M[1] * a[1] + M[2] * a[2];
  double y = M[3] * a[0] + M[4] * a[1] + M[5] * a[2];
  double z = M[6] * a[0] + M[7] * a[1] + M[8] * a[2];
  r[0] = x; r[1] = y; r[2] = z;
}

/* r = Mᵀ a */
static inline void m3_tmulv(double r[3], const double M[9], const double a[3]) {
  double x = M[0] * a[0] + M[3] * a[1] + M[6] * a[2];
  double y = M[1] * a[0] + M[4] * a[1] + M[7] * a[2];
  double z = M[2] * a[0] + M[5] * a[1] + M[8] * a[2];
  r[0] = x; r[1] = y; r[2] = z;
}

/* C = A B */
static inline void m3_mul(double C[9], const double A[9], const double B[9]) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

/* C = A Bᵀ */
static inline void m3_mult(double C[9], const double A[9], const double B[9]) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      C[3 * i + j] = A[3 * i] * B[3 * j] + A[3 * i + 1] * B[3 * j + 1] + A[3 * i + 2] * B[3 * j + 2];
}

static const double I3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
static const double Z3[3] = {0, 0, 0};

/* ------------------------------------------------------------ layout */

/* Number of coordinates with q̇ = u before a node type's quaternion, and
 * whether it has a quaternion. */
static void node_shape(int type, int *nlin, int *hasquat) {
  *hasquat = type == KS_JOINT_SPHERICAL || type == KS_JOINT_FREE || type == KS_JTREE_ROOT;
  switch (type) {
    case KS_JOINT_SPHERICAL: *nlin = 0; break;
    case KS_JOINT_FREE:
    case KS_JTREE_PARTICLE:
    case KS_JTREE_ROOT: *nlin = 3; break;
    default: *nlin = ks_joint_type_nq((ks_joint_type)type); break;
  }
}

/* Allocate n doubles (at least one), zeroed; counts a failure in *fail. */
static double *dalloc(size_t n, int *fail) {
  double *p = calloc(n ? n : 1, sizeof(double));
  if (!p) *fail = 1;
  return p;
}

/* n ints (at least one); counts a failure in *fail. */
static int *ialloc(size_t n, int *fail) {
  int *p = calloc(n ? n : 1, sizeof(int));
  if (!p) *fail = 1;
  return p;
}

static void joint_subspace(int type, int nu, const double *qj, const double R_rel[9], double Sw[18], double Sv[18]);
static void planar_positions(ks_jtree *T);

/* Whether a joint type's subspace (Sw, Sv) depends on its coordinates. */
static int subspace_varies(int type) {
  return type == KS_JOINT_SPHERICAL || type == KS_JOINT_UNIVERSAL || type == KS_JOINT_FREE;
}

/* Whether node type t keeps its body in the plane of its axis (revolute, planar
 * about n; prismatic along the plane; fixed). */
static int planar_type(int t) {
  return t == KS_JOINT_REVOLUTE || t == KS_JOINT_PRISMATIC || t == KS_JOINT_PLANAR || t == KS_JOINT_FIXED;
}

/* |a − (a·n) n| for the unit vector n. */
static double off_axis(const double a[3], const double n[3]) {
  double c[3];
  v3_cross(c, a, n);
  return sqrt(v3_dot(c, c));
}

/* Planar mode's arrays and eligibility: the model planar, every node's type
 * planar, and at q = 0 each subspace column's ω along n and v across it to
 * 1e-12 (then at every q: rotations about n keep both); I_nn = n_bᵀ I n_b with
 * n_b = Rᵀ n, constant. Turns planar mode on when eligible. */
static int planar_init(ks_jtree *T) {
  const ks_model *m = T->m;
  int n = T->n, fail = 0;
  if (!m->planar || T->nquat || T->nq != T->nu || n == 0) return 0;
  for (int i = 0; i < n; i++)
    if (T->node_joint[i] < 0 || !planar_type(T->node_type[i])) return 0;
  memcpy(T->pl.n, m->plane, 3 * sizeof(double));
  memcpy(T->pl.e1, m->plane + 3, 3 * sizeof(double));
  memcpy(T->pl.e2, m->plane + 6, 3 * sizeof(double));
  ks_jtree_positions(T, T->qpos); /* qpos: zeros from dalloc */
  T->have_pos = 0;
  const double *nn = T->pl.n, L = m->length_scale > 0 ? m->length_scale : 1.0, tol = 1e-12;
  for (int i = 0; i < n; i++)
    for (int k = 0; k < T->node_nu[i]; k++) {
      const double *w = T->S + 36 * i + 6 * k, *v = w + 3;
      double sw = sqrt(v3_dot(w, w)), sv = sqrt(v3_dot(v, v));
      if (off_axis(w, nn) > tol * sw || fabs(v3_dot(v, nn)) > tol * (sv + sw * L)) return 0;
    }
  size_t N = (size_t)n;
  T->pl.Inn = dalloc(N, &fail);
  T->pl.S = dalloc(9 * N, &fail);
  T->pl.Sf = dalloc(9 * N, &fail);
  T->pl.r = dalloc(2 * N, &fail);
  T->pl.rf = dalloc(2 * N, &fail);
  T->pl.arm = dalloc(2 * N, &fail);
  T->pl.w = dalloc(N, &fail);
  T->pl.v = dalloc(2 * N, &fail);
  T->pl.rel = dalloc(3 * N, &fail);
  T->pl.al = dalloc(N, &fail);
  T->pl.a = dalloc(2 * N, &fail);
  T->pl.W = dalloc(3 * N, &fail);
  T->pl.IA = dalloc(9 * N, &fail);
  T->pl.U = dalloc(9 * N, &fail);
  T->pl.Dinv = dalloc(9 * N, &fail);
  T->pl.dpar = dalloc(2 * N, &fail);
  T->pl.pb = dalloc(3 * N, &fail);
  T->pl.acc = dalloc(3 * N, &fail);
  if (fail) return KS_ERR_MEMORY;
  for (int i = 0; i < n; i++) {
    const double *Ib = m->body_inertia + 9 * T->node_body[i];
    double nb[3], Inb[3];
    m3_tmulv(nb, T->xR + 9 * i, nn);
    m3_mulv(Inb, Ib, nb);
    T->pl.Inn[i] = v3_dot(nb, Inb);
  }
  T->planar_ok = T->planar = 1;
  return 0;
}

/* Planar mode on (when eligible) or off. */
int ks_jtree_set_planar(ks_jtree *T, int on) {
  T->planar = on && T->planar_ok;
  T->have_pos = T->have_vel = 0;
  T->wsub_stale = 0;
  return T->planar;
}

/* Build the tree layout. */
int ks_jtree_init(ks_jtree *T, const ks_model *m) {
  memset(T, 0, sizeof *T);
  T->m = m;
  int n = m->nbody, fail = 0;
  size_t N = (size_t)n;
  T->n = n;
  T->node_body = ialloc(N, &fail);
  T->node_parent = ialloc(N, &fail);
  T->node_joint = ialloc(N, &fail);
  T->node_type = ialloc(N, &fail);
  T->node_rev = ialloc(N, &fail);
  T->node_qadr = ialloc(N, &fail);
  T->node_uadr = ialloc(N, &fail);
  T->node_nq = ialloc(N, &fail);
  T->node_nu = ialloc(N, &fail);
  T->node_nlin = ialloc(N, &fail);
  T->node_quat = ialloc(N, &fail);
  T->node_frame_id = ialloc(N, &fail);
  T->body_node = ialloc(N, &fail);
  T->node_idiag = ialloc(N, &fail);
  T->joint_node = ialloc((size_t)m->njoint, &fail);
  if (fail) return KS_ERR_MEMORY;
  for (int j = 0; j < m->njoint; j++) T->joint_node[j] = -1;
  int nq = 0, nu = 0, nquat = 0;
  for (int i = 0; i < n; i++) {
    int b = m->tree_order[i], j = m->body_tree_joint[b];
    T->node_body[i] = b;
    T->body_node[b] = i;
    T->node_joint[i] = j;
    if (j >= 0) T->joint_node[j] = i;
    int particle = j < 0 && m->body_particle[b];
    T->node_type[i] = j >= 0 ? m->joint_type[j] : particle ? KS_JTREE_PARTICLE : KS_JTREE_ROOT;
    T->node_rev[i] = j >= 0 ? m->joint_reversed[j] : 0;
    T->node_nq[i] = j >= 0 ? m->joint_nq[j] : particle ? 3 : 7;
    T->node_nu[i] = j >= 0 ? m->joint_nu[j] : particle ? 3 : 6;
    T->node_qadr[i] = nq;
    T->node_uadr[i] = nu;
    int nlin, hq;
    node_shape(T->node_type[i], &nlin, &hq);
    T->node_nlin[i] = nlin;
    T->node_quat[i] = hq ? nquat++ : -1;
    {
      const double *Ib = m->body_inertia + 9 * b;
      T->node_idiag[i] = Ib[1] == 0 && Ib[2] == 0 && Ib[3] == 0 && Ib[5] == 0 && Ib[6] == 0 && Ib[7] == 0;
    }
    if (j >= 0)
      T->node_frame_id[i] = (!memcmp(m->joint_prot + 9 * j, I3, sizeof I3) ? 1 : 0) |
                            (!memcmp(m->joint_crot + 9 * j, I3, sizeof I3) ? 2 : 0);
    nq += T->node_nq[i];
    nu += T->node_nu[i];
    if (T->node_nu[i] > T->nmax_u) T->nmax_u = T->node_nu[i];
  }
  for (int i = 0; i < n; i++) {
    int pb = m->body_tree_parent[T->node_body[i]];
    T->node_parent[i] = pb >= 0 ? T->body_node[pb] : -1;
  }
  T->nq = nq;
  T->nu = nu;
  T->qdot_identity = nquat == 0 && nq == nu;
  T->nquat = nquat;
  T->quat_node = ialloc((size_t)nquat, &fail);
  if (fail) return KS_ERR_MEMORY;
  for (int i = 0; i < n; i++)
    if (T->node_quat[i] >= 0) T->quat_node[T->node_quat[i]] = i;
  T->qpos = dalloc((size_t)nq, &fail);
  T->xR = dalloc(9 * N, &fail);
  T->xr = dalloc(3 * N, &fail);
  T->FP = dalloc(9 * N, &fail);
  T->oC = dalloc(3 * N, &fail);
  T->dPC = dalloc(3 * N, &fail);
  T->Sw = dalloc(18 * N, &fail);
  T->Sv = dalloc(18 * N, &fail);
  T->S = dalloc(36 * N, &fail);
  T->xw = dalloc(3 * N, &fail);
  T->xv = dalloc(3 * N, &fail);
  T->ww = dalloc(3 * N, &fail);
  T->pw = dalloc(3 * N, &fail);
  T->xal = dalloc(3 * N, &fail);
  T->xa = dalloc(3 * N, &fail);
  T->fext = dalloc(6 * N, &fail);
  T->wsub = dalloc(6 * N, &fail);
  T->IA = dalloc(36 * N, &fail);
  T->U = dalloc(36 * N, &fail);
  T->Dinv = dalloc(36 * N, &fail);
  T->Sf = dalloc(36 * N, &fail);
  T->dpar = dalloc(3 * N, &fail);
  T->xrf = dalloc(3 * N, &fail);
  T->pb = dalloc(6 * N, &fail);
  T->acc = dalloc(6 * N, &fail);
  T->tmpu = dalloc((size_t)nu, &fail);
  T->uvel = dalloc((size_t)nu, &fail);
  if (fail) return KS_ERR_MEMORY;
  for (int i = 0; i < n; i++) /* subspaces that do not turn with q: once here */
    if (T->node_joint[i] >= 0 && !subspace_varies(T->node_type[i]))
      joint_subspace(T->node_type[i], T->node_nu[i], NULL, I3, T->Sw + 18 * i, T->Sv + 18 * i);
  return planar_init(T);
}

/* Free the layout and workspaces. */
void ks_jtree_free(ks_jtree *T) {
  void *p[] = {T->node_body, T->node_parent, T->node_joint, T->node_type, T->node_rev, T->node_qadr,
               T->node_uadr, T->node_nq, T->node_nu, T->node_nlin, T->node_quat, T->body_node, T->joint_node,
               T->node_frame_id, T->node_idiag, T->quat_node, T->qpos, T->xR, T->xr, T->FP, T->oC, T->dPC, T->Sw, T->Sv, T->S, T->xw, T->xv,
               T->ww, T->pw, T->xal, T->xa, T->fext, T->wsub, T->IA, T->U, T->Dinv, T->Sf, T->dpar,
               T->xrf, T->pb, T->acc, T->tmpu, T->uvel, T->pl.Inn, T->pl.S, T->pl.Sf, T->pl.r, T->pl.rf,
               T->pl.arm, T->pl.w, T->pl.v, T->pl.rel, T->pl.al, T->pl.a, T->pl.W, T->pl.IA, T->pl.U,
               T->pl.Dinv, T->pl.dpar, T->pl.pb, T->pl.acc};
  for (size_t k = 0; k < sizeof p / sizeof p[0]; k++) free(p[k]);
  memset(T, 0, sizeof *T);
}

/* ------------------------------------------------------------ kinematics */

/* Joint subspace in parent-frame axes: the relative angular velocity (Sw) and
 * origin velocity (Sv) per unit of each rate, column k at 3k; R_rel the
 * relative rotation of the joint's child frame. */
static void joint_subspace(int type, int nu, const double *qj, const double R_rel[9], double Sw[18], double Sv[18]) {
  memset(Sw, 0, 3 * (size_t)nu * sizeof(double)); /* only the nu columns are read */
  memset(Sv, 0, 3 * (size_t)nu * sizeof(double));
  switch (type) {
    case KS_JOINT_REVOLUTE: Sw[2] = 1; break;
    case KS_JOINT_PRISMATIC: Sv[2] = 1; break;
    case KS_JOINT_SPHERICAL:
      for (int k = 0; k < 3; k++)
        for (int i = 0; i < 3; i++) Sw[3 * k + i] = R_rel[3 * i + k];
      break;
    case KS_JOINT_UNIVERSAL:
      Sw[2] = 1;
      Sw[3] = cos(qj[0]);
      Sw[4] = sin(qj[0]);
      break;
    case KS_JOINT_CYLINDRICAL: Sv[2] = 1; Sw[5] = 1; break;
    case KS_JOINT_PLANAR: Sv[0] = 1; Sv[4] = 1; Sw[8] = 1; break;
    case KS_JOINT_FREE:
      Sv[0] = Sv[4] = Sv[8] = 1;
      for (int k = 0; k < 3; k++)
        for (int i = 0; i < 3; i++) Sw[3 * (3 + k) + i] = R_rel[3 * i + k];
      break;
    default: break;
  }
}

/* Poses, joint frames and motion subspaces. */
void ks_jtree_positions(ks_jtree *T, const double *q) {
  const ks_model *m = T->m;
  if (T->nq > 0) memcpy(T->qpos, q, sizeof(double) * (size_t)T->nq); /* q may be NULL without coordinates */
  T->have_pos = 1;
  T->have_vel = 0;
  for (int i = 0; i < T->n; i++) {
    int j = T->node_joint[i], pi = T->node_parent[i];
    const double *qi = q + T->node_qadr[i];
    double *R = T->xR + 9 * i, *r = T->xr + 3 * i, *S = T->S + 36 * i;
    if (j < 0) { /* floating root: its own maximal coordinates */
      int particle = T->node_type[i] == KS_JTREE_PARTICLE;
      memcpy(r, qi, 3 * sizeof(double));
      if (particle) memcpy(R, I3, sizeof I3); else ks_quat_to_mat(R, qi + 3);
      memset(S, 0, 36 * sizeof(double));
      for (int k = 0; k < 3; k++) {
        S[6 * k + 3 + k] = 1;
        if (!particle)
          for (int a = 0; a < 3; a++) S[6 * (3 + k) + a] = R[3 * a + k];
      }
      continue;
    }
    const double *RA = pi >= 0 ? T->xR + 9 * pi : I3, *rA = pi >= 0 ? T->xr + 3 * pi : Z3;
    const double *sP = m->joint_ppos + 3 * j, *RsP = m->joint_prot + 9 * j;
    const double *sC = m->joint_cpos + 3 * j, *RsC = m->joint_crot + 9 * j;
    double p[3], Rr[9], F[9], t[3];
    double *FP = T->FP + 9 * i, *oC = T->oC + 3 * i, *d = T->dPC + 3 * i;
    int idP = T->node_frame_id[i] & 1, idC = T->node_frame_id[i] & 2; /* frames without rotation */
    if (T->node_type[i] == KS_JOINT_REVOLUTE) {
      /* rotation about the frames' common z, no offset: F Rz mixes two columns */
      double c = cos(qi[0]), sn = sin(qi[0]);
      if (!T->node_rev[i]) {
        m3_mulv(t, RA, sP);
        for (int a = 0; a < 3; a++) oC[a] = rA[a] + t[a];
        if (idP) memcpy(FP, RA, sizeof F); else m3_mul(FP, RA, RsP);
        double *G = idC ? R : F;
        for (int a = 0; a < 3; a++) {
          const double *f = FP + 3 * a;
          G[3 * a] = f[0] * c + f[1] * sn;
          G[3 * a + 1] = f[1] * c - f[0] * sn;
          G[3 * a + 2] = f[2];
        }
        if (!idC) m3_mult(R, F, RsC);
        m3_mulv(t, R, sC);
        for (int a = 0; a < 3; a++) r[a] = oC[a] - t[a];
      } else {
        m3_mulv(t, RA, sC);
        for (int a = 0; a < 3; a++) oC[a] = rA[a] + t[a];
        if (idC) memcpy(F, RA, sizeof F); else m3_mul(F, RA, RsC);
        for (int a = 0; a < 3; a++) {
          const double *f = F + 3 * a;
          FP[3 * a] = f[0] * c - f[1] * sn;
          FP[3 * a + 1] = f[0] * sn + f[1] * c;
          FP[3 * a + 2] = f[2];
        }
        if (idP) memcpy(R, FP, sizeof F); else m3_mult(R, FP, RsP);
        m3_mulv(t, R, sP);
        for (int a = 0; a < 3; a++) r[a] = oC[a] - t[a];
      }
      d[0] = d[1] = d[2] = 0;
      double sg = T->node_rev[i] ? -1.0 : 1.0, arm[3], w[3] = {FP[2], FP[5], FP[8]}, v[3];
      for (int a = 0; a < 3; a++) arm[a] = r[a] - oC[a];
      v3_cross(v, w, arm);
      for (int a = 0; a < 3; a++) {
        S[a] = sg * w[a];
        S[3 + a] = sg * v[a];
      }
      continue;
    }
    ks_joint_relative_pose(T->node_type[i], qi, p, Rr);
    if (!T->node_rev[i]) {
      double oP[3];
      m3_mulv(t, RA, sP);
      for (int a = 0; a < 3; a++) oP[a] = rA[a] + t[a];
      if (idP) memcpy(FP, RA, sizeof F); else m3_mul(FP, RA, RsP);
      m3_mulv(d, FP, p);
      for (int a = 0; a < 3; a++) oC[a] = oP[a] + d[a];
      if (idC) {
        m3_mul(R, FP, Rr);
      } else {
        m3_mul(F, FP, Rr); /* child frame axes */
        m3_mult(R, F, RsC);
      }
      m3_mulv(t, R, sC);
      for (int a = 0; a < 3; a++) r[a] = oC[a] - t[a];
    } else {
      double oP[3];
      m3_mulv(t, RA, sC);
      for (int a = 0; a < 3; a++) oC[a] = rA[a] + t[a];
      if (idC) memcpy(F, RA, sizeof F); else m3_mul(F, RA, RsC); /* child frame axes */
      m3_mult(FP, F, Rr);
      m3_mulv(d, FP, p);
      for (int a = 0; a < 3; a++) oP[a] = oC[a] - d[a];
      if (idP) memcpy(R, FP, sizeof F); else m3_mult(R, FP, RsP);
      m3_mulv(t, R, sP);
      for (int a = 0; a < 3; a++) r[a] = oP[a] - t[a];
    }
    double *Sw = T->Sw + 18 * i, *Sv = T->Sv + 18 * i;
    if (subspace_varies(T->node_type[i])) joint_subspace(T->node_type[i], T->node_nu[i], qi, Rr, Sw, Sv);
    double sg = T->node_rev[i] ? -1.0 : 1.0, arm[3];
    for (int a = 0; a < 3; a++) arm[a] = r[a] - oC[a];
    for (int k = 0; k < T->node_nu[i]; k++) {
      double w[3], v[3];
      m3_mulv(w, FP, Sw + 3 * k);
      m3_mulv(v, FP, Sv + 3 * k);
      v3_cross_add(v, w, arm);
      for (int a = 0; a < 3; a++) {
        S[6 * k + a] = sg * w[a];
        S[6 * k + 3 + a] = sg * v[a];
      }
    }
  }
  if (T->planar) planar_positions(T);
}

/* Planar mode's share of the position stage: mass centres, arms r − oC and
 * the subspace columns in the plane's axes, from the 3-D poses and S. */
static void planar_positions(ks_jtree *T) {
  const double *e1 = T->pl.e1, *e2 = T->pl.e2, *nn = T->pl.n;
  for (int i = 0; i < T->n; i++) {
    const double *r = T->xr + 3 * i, *oC = T->oC + 3 * i, *S = T->S + 36 * i;
    double arm[3], *Sp = T->pl.S + 9 * i;
    for (int a = 0; a < 3; a++) arm[a] = r[a] - oC[a];
    T->pl.r[2 * i] = v3_dot(e1, r);
    T->pl.r[2 * i + 1] = v3_dot(e2, r);
    T->pl.arm[2 * i] = v3_dot(e1, arm);
    T->pl.arm[2 * i + 1] = v3_dot(e2, arm);
    for (int k = 0; k < T->node_nu[i]; k++) {
      const double *c = S + 6 * k;
      Sp[3 * k] = v3_dot(nn, c);
      Sp[3 * k + 1] = v3_dot(e1, c + 3);
      Sp[3 * k + 2] = v3_dot(e2, c + 3);
    }
  }
}

/* Node i's motion subspace times x (its nu rates or their derivatives), in the
 * joint's parent-frame axes: the angular part wr = Σ Sw_k x_k, the origin's pr = Σ Sv_k x_k. */
static void subspace_times(const ks_jtree *T, int i, const double *x, double wr[3], double pr[3]) {
  const double *Sw = T->Sw + 18 * i, *Sv = T->Sv + 18 * i;
  for (int a = 0; a < 3; a++) wr[a] = pr[a] = 0;
  for (int k = 0; k < T->node_nu[i]; k++)
    for (int a = 0; a < 3; a++) {
      wr[a] += Sw[3 * k + a] * x[k];
      pr[a] += Sv[3 * k + a] * x[k];
    }
}

/* Planar twists: the relative twist S u, ω = ω_A + S_ω u, v = v_A + ω_A × ρ + S_v u
 * (ρ = r − r_A), and their 3-D images xw = ω n, xv = v₁ e1 + v₂ e2. */
static void planar_velocities(ks_jtree *T, const double *u) {
  const double *nn = T->pl.n, *e1 = T->pl.e1, *e2 = T->pl.e2;
  for (int i = 0; i < T->n; i++) {
    int pi = T->node_parent[i], nu = T->node_nu[i];
    const double *ui = u + T->node_uadr[i], *S = T->pl.S + 9 * i, *r = T->pl.r + 2 * i;
    double *rel = T->pl.rel + 3 * i, w = 0, v0 = 0, v1 = 0;
    if (nu == 1) {
      rel[0] = S[0] * ui[0];
      rel[1] = S[1] * ui[0];
      rel[2] = S[2] * ui[0];
    } else {
      rel[0] = rel[1] = rel[2] = 0;
      for (int k = 0; k < nu; k++)
        for (int a = 0; a < 3; a++) rel[a] += S[3 * k + a] * ui[k];
    }
    if (pi >= 0) {
      const double *vA = T->pl.v + 2 * pi, *rA = T->pl.r + 2 * pi;
      w = T->pl.w[pi];
      v0 = vA[0] - w * (r[1] - rA[1]);
      v1 = vA[1] + w * (r[0] - rA[0]);
    }
    w += rel[0];
    v0 += rel[1];
    v1 += rel[2];
    T->pl.w[i] = w;
    T->pl.v[2 * i] = v0;
    T->pl.v[2 * i + 1] = v1;
    double *xw = T->xw + 3 * i, *xv = T->xv + 3 * i;
    for (int a = 0; a < 3; a++) {
      xw[a] = w * nn[a];
      xv[a] = v0 * e1[a] + v1 * e2[a];
    }
  }
}

/* Twists from the speeds. */
void ks_jtree_velocities(ks_jtree *T, const double *q, const double *u) {
  if (T->nu > 0) memcpy(T->uvel, u, sizeof(double) * (size_t)T->nu); /* u may be NULL without speeds */
  T->have_vel = T->have_pos;
  if (T->planar) {
    planar_velocities(T, u);
    return;
  }
  for (int i = 0; i < T->n; i++) {
    int j = T->node_joint[i], pi = T->node_parent[i], nu = T->node_nu[i];
    const double *ui = u + T->node_uadr[i];
    const double *R = T->xR + 9 * i, *r = T->xr + 3 * i;
    double *w = T->xw + 3 * i, *v = T->xv + 3 * i;
    if (j < 0) {
      memcpy(v, ui, 3 * sizeof(double));
      if (nu == 3) w[0] = w[1] = w[2] = 0; /* floating particle */
      else m3_mulv(w, R, ui + 3);
      continue;
    }
    const double *wA = pi >= 0 ? T->xw + 3 * pi : Z3, *vA = pi >= 0 ? T->xv + 3 * pi : Z3;
    const double *rA = pi >= 0 ? T->xr + 3 * pi : Z3;
    const double *FP = T->FP + 9 * i, *oC = T->oC + 3 * i;
    double *ww = T->ww + 3 * i, *pw = T->pw + 3 * i, rel[3], arm[3], dr[3];
    if (T->node_type[i] == KS_JOINT_REVOLUTE) { /* about the frame's z, origin fixed: the
                                                   twist adds the motion subspace S times u */
      const double *Si = T->S + 36 * i;
      double dr2[3], u0 = ui[0];
      for (int a = 0; a < 3; a++) {
        ww[a] = FP[3 * a + 2] * u0;
        pw[a] = 0;
        dr2[a] = r[a] - rA[a];
      }
      v3_cross(v, wA, dr2);
      for (int a = 0; a < 3; a++) {
        w[a] = wA[a] + Si[a] * u0;
        v[a] += vA[a] + Si[3 + a] * u0;
      }
      continue;
    } else {
      double wr[3], pr[3];
      subspace_times(T, i, ui, wr, pr);
      m3_mulv(ww, FP, wr);
      m3_mulv(pw, FP, pr);
    }
    for (int a = 0; a < 3; a++) {
      arm[a] = r[a] - oC[a];
      dr[a] = r[a] - rA[a];
      rel[a] = pw[a];
    }
    v3_cross_add(rel, ww, arm);
    double sg = T->node_rev[i] ? -1.0 : 1.0;
    v3_cross(v, wA, dr);
    for (int a = 0; a < 3; a++) {
      w[a] = wA[a] + sg * ww[a];
      v[a] += vA[a] + sg * rel[a];
    }
  }
  (void)q;
}

/* ------------------------------------------------------------ forces */

/* Add force F (world) at world point x and moment M (world, may be NULL) to body b. */
static void add_wrench(ks_jtree *T, int b, const double F[3], const double x[3], const double M[3]) {
  if (b < 0) return;
  int i = T->body_node[b];
  double *f = T->fext + 6 * i, arm[3];
  for (int a = 0; a < 3; a++) arm[a] = x[a] - T->xr[3 * i + a];
  v3_cross_add(f, arm, F);
  for (int a = 0; a < 3; a++) {
    if (M) f[a] += M[a];
    f[3 + a] += F[a];
  }
}

/* World position and velocity of the point at body-axes offset s on body b (ground: world point). */
static void body_point(const ks_jtree *T, int b, const double s[3], double x[3], double vel[3]) {
  if (b < 0) {
    memcpy(x, s, 3 * sizeof(double));
    vel[0] = vel[1] = vel[2] = 0;
    return;
  }
  int i = T->body_node[b];
  double rho[3];
  m3_mulv(rho, T->xR + 9 * i, s);
  for (int a = 0; a < 3; a++) x[a] = T->xr[3 * i + a] + rho[a];
  v3_cross(vel, T->xw + 3 * i, rho);
  for (int a = 0; a < 3; a++) vel[a] += T->xv[3 * i + a];
}

/* Applied wrenches: gravity, joint torques/forces, springs (as ks_maximal_forces). */
void ks_jtree_applied(ks_jtree *T, double t) {
  const ks_model *m = T->m;
  for (int i = 0; i < T->n; i++) {
    double *f = T->fext + 6 * i, mass = m->body_mass[T->node_body[i]];
    f[0] = f[1] = f[2] = 0;
    for (int a = 0; a < 3; a++) f[3 + a] = mass * m->gravity[a];
  }
  for (int k = 0; k < m->nforce; k++) {
    if (m->force_type[k] == KS_FORCE_JOINT_TORQUE) {
      int j = m->force_joint[k], i = T->joint_node[j];
      const double *oC = T->oC + 3 * i;
      double F[2][3], M[2][3];
      ks_joint_torque_wrench(m, k, T->FP + 9 * i, F, M);
      add_wrench(T, m->joint_child[j], F[1], oC, M[1]);
      add_wrench(T, m->joint_parent[j], F[0], oC, M[0]);
    } else {
      int b1 = m->force_body[2 * k], b2 = m->force_body[2 * k + 1];
      double x1[3], x2[3], v1[3], v2[3], d[3], dv[3], F[3], nF[3];
      body_point(T, b1, m->force_point + 6 * k, x1, v1);
      body_point(T, b2, m->force_point + 6 * k + 3, x2, v2);
      for (int a = 0; a < 3; a++) {
        d[a] = x2[a] - x1[a];
        dv[a] = v2[a] - v1[a];
      }
      double len = sqrt(v3_dot(d, d));
      if (len <= 0) continue; /* coincident points: no direction, no force */
      double ks = m->force_spring[3 * k], cs = m->force_spring[3 * k + 1], l0 = m->force_spring[3 * k + 2];
      double tension = ks * (len - l0) + cs * v3_dot(d, dv) / len;
      for (int a = 0; a < 3; a++) {
        F[a] = d[a] * tension / len;
        nF[a] = -F[a];
      }
      add_wrench(T, b1, F, x1, NULL);
      add_wrench(T, b2, nF, x2, NULL);
    }
  }
  (void)t;
}

/* ------------------------------------------------------------ inverse dynamics */

/* Body i's inertia wrench minus its applied wrench, about the mass centre, into wsub
 * (from its twist xw and accelerations xal, xa). */
static void body_wrench(ks_jtree *T, int i) {
  const ks_model *m = T->m;
  int b = T->node_body[i];
  const double *R = T->xR + 9 * i, *w = T->xw + 3 * i, *al = T->xal + 3 * i, *acc = T->xa + 3 * i;
  const double *Ib = m->body_inertia + 9 * b;
  double wb[3], alb[3], h[3], n[3], nb[3];
  m3_tmulv(wb, R, w);
  m3_tmulv(alb, R, al);
  if (T->node_idiag[i]) {
    for (int a = 0; a < 3; a++) {
      nb[a] = Ib[4 * a] * alb[a];
      h[a] = Ib[4 * a] * wb[a];
    }
  } else {
    m3_mulv(nb, Ib, alb);
    m3_mulv(h, Ib, wb);
  }
  v3_cross_add(nb, wb, h);
  m3_mulv(n, R, nb);
  double *W = T->wsub + 6 * i, *f = T->fext + 6 * i, mass = m->body_mass[b];
  for (int a = 0; a < 3; a++) {
    W[a] = n[a] - f[a];
    W[3 + a] = mass * acc[a] - f[3 + a];
  }
}

/* The body wrenches summed inward over the subtrees (moments moved to each
 * node's mass centre) and, tau not NULL, projected: tau = Sᵀ W. */
static void wrench_inward(ks_jtree *T, double *tau) {
  for (int i = T->n - 1; i >= 0; i--) {
    const double *W = T->wsub + 6 * i, *S = T->S + 36 * i;
    if (tau) {
      double *ti = tau + T->node_uadr[i];
      for (int k = 0; k < T->node_nu[i]; k++) {
        const double *s = S + 6 * k;
        ti[k] = s[0] * W[0] + s[1] * W[1] + s[2] * W[2] + s[3] * W[3] + s[4] * W[4] + s[5] * W[5];
      }
    }
    int pi = T->node_parent[i];
    if (pi < 0) continue;
    double *Wp = T->wsub + 6 * pi, dr[3];
    for (int a = 0; a < 3; a++) dr[a] = T->xr[3 * i + a] - T->xr[3 * pi + a];
    v3_cross_add(Wp, dr, W + 3);
    for (int a = 0; a < 3; a++) {
      Wp[a] += W[a];
      Wp[3 + a] += W[3 + a];
    }
  }
}

static void planar_accelerations(ks_jtree *T, const double *u, const double *ud);
static void planar_inward(ks_jtree *T, double *tau);

/* Accelerations outward, then the inertia-minus-applied wrenches inward,
 * projected on each joint's motion subspace: tau = M ud + C − f. */
void ks_jtree_inverse_dynamics(ks_jtree *T, const double *q, const double *u, const double *ud,
                               double *tau) {
  if (T->planar) {
    planar_accelerations(T, u, ud);
    planar_inward(T, tau);
    return;
  }
  for (int i = 0; i < T->n; i++) {
    int j = T->node_joint[i], pi = T->node_parent[i], nu = T->node_nu[i];
    const double *udi = ud + T->node_uadr[i];
    const double *R = T->xR + 9 * i, *r = T->xr + 3 * i, *w = T->xw + 3 * i;
    double *al = T->xal + 3 * i, *acc = T->xa + 3 * i;
    if (j < 0) {
      memcpy(acc, udi, 3 * sizeof(double));
      if (nu == 3) al[0] = al[1] = al[2] = 0; /* floating particle */
      else m3_mulv(al, R, udi + 3);
    } else {
      const double *wA = pi >= 0 ? T->xw + 3 * pi : Z3, *rA = pi >= 0 ? T->xr + 3 * pi : Z3;
      const double *alA = pi >= 0 ? T->xal + 3 * pi : Z3, *aA = pi >= 0 ? T->xa + 3 * pi : Z3;
      const double *FP = T->FP + 9 * i;
      const double *oC = T->oC + 3 * i, *d = T->dPC + 3 * i, *ww = T->ww + 3 * i, *pw = T->pw + 3 * i;
      double wd[3], pd[3];
      if (T->node_type[i] == KS_JOINT_REVOLUTE) {
        for (int a = 0; a < 3; a++) {
          wd[a] = FP[3 * a + 2] * udi[0];
          pd[a] = 0;
        }
      } else {
        double wdr[3], pdr[3];
        subspace_times(T, i, udi, wdr, pdr);
        if (T->node_type[i] == KS_JOINT_UNIVERSAL) { /* Ṡw u: the second axis turns with q1 */
          const double *qi = q + T->node_qadr[i], *ui = u + T->node_uadr[i];
          wdr[0] -= ui[0] * ui[1] * sin(qi[0]);
          wdr[1] += ui[0] * ui[1] * cos(qi[0]);
        }
        m3_mulv(wd, FP, wdr);
        m3_mulv(pd, FP, pdr);
      }
      /* acceleration of the tree parent's point at oC */
      double rhoA[3], aAo[3], t[3];
      for (int a = 0; a < 3; a++) rhoA[a] = oC[a] - rA[a];
      v3_cross(t, wA, rhoA);
      v3_cross(aAo, wA, t);
      v3_cross_add(aAo, alA, rhoA);
      for (int a = 0; a < 3; a++) aAo[a] += aA[a];
      double ao[3], rho[3];
      if (!T->node_rev[i]) {
        v3_cross(al, wA, ww);
        for (int a = 0; a < 3; a++) al[a] += alA[a] + wd[a];
        if (T->node_type[i] == KS_JOINT_REVOLUTE) { /* pw = pd = 0 */
          for (int a = 0; a < 3; a++) {
            ao[a] = aAo[a];
            rho[a] = r[a] - oC[a];
          }
        } else {
          v3_cross(ao, wA, pw);
          for (int a = 0; a < 3; a++) {
            ao[a] = aAo[a] + 2 * ao[a] + pd[a]; /* child frame origin on this body */
            rho[a] = r[a] - oC[a];
          }
        }
      } else {
        v3_cross(al, w, ww);
        for (int a = 0; a < 3; a++) al[a] = alA[a] - al[a] - wd[a];
        double c1[3], c2[3];
        v3_cross(t, w, d);
        v3_cross(c1, w, t);
        v3_cross(c2, w, pw);
        v3_cross_add(c1, al, d);
        for (int a = 0; a < 3; a++) {
          ao[a] = aAo[a] - c1[a] - 2 * c2[a] - pd[a]; /* parent frame origin on this body */
          rho[a] = r[a] - oC[a] + d[a];
        }
      }
      v3_cross(t, w, rho);
      v3_cross(acc, w, t);
      v3_cross_add(acc, al, rho);
      for (int a = 0; a < 3; a++) acc[a] += ao[a];
    }
    body_wrench(T, i);
  }
  wrench_inward(T, tau);
  T->wsub_stale = 0;
}

/* Planar accelerations outward (α = α_A + S_ω u̇; a = a_A + α_A × ρ − ω_A² ρ +
 * 2 ω_A × S_v u + S_v u̇ − ω_rel² (r − oC), and for a reversed planar joint
 * −2 ω_rel × ṗ of its parent-frame origin), their 3-D images xal, xa, and each
 * body's inertia-minus-applied wrench (I_nn α − n·M, m a − F in the plane). */
static void planar_accelerations(ks_jtree *T, const double *u, const double *ud) {
  const ks_model *m = T->m;
  const double *nn = T->pl.n, *e1 = T->pl.e1, *e2 = T->pl.e2;
  for (int i = 0; i < T->n; i++) {
    int pi = T->node_parent[i], nu = T->node_nu[i], b = T->node_body[i];
    const double *udi = ud + T->node_uadr[i], *S = T->pl.S + 9 * i, *rel = T->pl.rel + 3 * i;
    const double *arm = T->pl.arm + 2 * i, *r = T->pl.r + 2 * i;
    double ar0, ar1, ar2;
    if (nu == 1) {
      ar0 = S[0] * udi[0];
      ar1 = S[1] * udi[0];
      ar2 = S[2] * udi[0];
    } else {
      ar0 = ar1 = ar2 = 0;
      for (int k = 0; k < nu; k++) {
        ar0 += S[3 * k] * udi[k];
        ar1 += S[3 * k + 1] * udi[k];
        ar2 += S[3 * k + 2] * udi[k];
      }
    }
    double wr = rel[0], al = ar0, a0 = ar1 - wr * wr * arm[0], a1 = ar2 - wr * wr * arm[1];
    if (T->node_rev[i] && T->node_type[i] == KS_JOINT_PLANAR) { /* ṗ = −(S_v0 u0 + S_v1 u1) */
      const double *ui = u + T->node_uadr[i];
      double p0 = -(S[1] * ui[0] + S[4] * ui[1]), p1 = -(S[2] * ui[0] + S[5] * ui[1]);
      a0 += 2 * wr * p1;
      a1 -= 2 * wr * p0;
    }
    if (pi >= 0) {
      const double *aA = T->pl.a + 2 * pi, *rA = T->pl.r + 2 * pi;
      double wA = T->pl.w[pi], alA = T->pl.al[pi], rho0 = r[0] - rA[0], rho1 = r[1] - rA[1];
      al += alA;
      a0 += aA[0] - alA * rho1 - wA * wA * rho0 - 2 * wA * rel[2];
      a1 += aA[1] + alA * rho0 - wA * wA * rho1 + 2 * wA * rel[1];
    }
    T->pl.al[i] = al;
    T->pl.a[2 * i] = a0;
    T->pl.a[2 * i + 1] = a1;
    double *xal = T->xal + 3 * i, *xa = T->xa + 3 * i;
    for (int a = 0; a < 3; a++) {
      xal[a] = al * nn[a];
      xa[a] = a0 * e1[a] + a1 * e2[a];
    }
    const double *f = T->fext + 6 * i;
    double *W = T->pl.W + 3 * i, mass = m->body_mass[b];
    W[0] = T->pl.Inn[i] * al - v3_dot(nn, f);
    W[1] = mass * a0 - v3_dot(e1, f + 3);
    W[2] = mass * a1 - v3_dot(e2, f + 3);
  }
  T->wsub_stale = 1;
}

/* Planar subtree wrenches inward and tau = Sᵀ W. */
static void planar_inward(ks_jtree *T, double *tau) {
  for (int i = T->n - 1; i >= 0; i--) {
    const double *W = T->pl.W + 3 * i, *S = T->pl.S + 9 * i;
    double *ti = tau + T->node_uadr[i];
    for (int k = 0; k < T->node_nu[i]; k++) ti[k] = S[3 * k] * W[0] + S[3 * k + 1] * W[1] + S[3 * k + 2] * W[2];
    int pi = T->node_parent[i];
    if (pi < 0) continue;
    double *Wp = T->pl.W + 3 * pi, dr0 = T->pl.r[2 * i] - T->pl.r[2 * pi], dr1 = T->pl.r[2 * i + 1] - T->pl.r[2 * pi + 1];
    Wp[0] += W[0] + dr0 * W[2] - dr1 * W[1];
    Wp[1] += W[1];
    Wp[2] += W[2];
  }
}

/* The 3-D subtree wrenches of the last accelerations (planar mode: on demand). */
void ks_jtree_loads(ks_jtree *T) {
  if (!T->wsub_stale) return;
  for (int i = 0; i < T->n; i++) body_wrench(T, i);
  wrench_inward(T, NULL);
  T->wsub_stale = 0;
}

/* ------------------------------------------------------------ articulated-body factorisation */

/* Shift a spatial inertia (row-major 6x6, at point B) to point A, B − A = d,
 * and add it to out: out += Xᵀ I X with X the motion transform from A to B. */
void ks_jtree_inertia_shift_add(double out[36], const double I[36], const double d[3]) {
  /* With D = [d]x: A' = A - B D + D Bᵀ - D C D, B' = B + D C, C' = C; each product
   * by cross products: E = D C (columns d x C_j), G = -B D (rows d x B_i),
   * H = -D C D = -E D (rows d x E_i), so A' = A + G + Gᵀ + H, B' = B + E. */
  double B[9], C[9], E[9], G[9], H[9];
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++) {
      B[3 * r + c] = I[6 * r + 3 + c];
      C[3 * r + c] = I[6 * (3 + r) + 3 + c];
    }
  for (int j = 0; j < 3; j++) {
    double cj[3] = {C[j], C[3 + j], C[6 + j]}, e[3];
    v3_cross(e, d, cj);
    E[j] = e[0];
    E[3 + j] = e[1];
    E[6 + j] = e[2];
  }
  for (int i = 0; i < 3; i++) {
    v3_cross(G + 3 * i, d, B + 3 * i);
    v3_cross(H + 3 * i, d, E + 3 * i);
  }
  for (int r = 0; r < 3; r++) {
    for (int c = 0; c < 3; c++) {
      double b = B[3 * r + c] + E[3 * r + c];
      out[6 * r + 3 + c] += b;
      out[6 * (3 + c) + r] += b;
    }
    for (int c = r; c < 3; c++) { /* A' and C' are symmetric: the upper triangles, mirrored */
      double a = I[6 * r + c] + G[3 * r + c] + G[3 * c + r] + H[3 * r + c], cc = C[3 * r + c];
      out[6 * r + c] += a;
      out[6 * (3 + r) + 3 + c] += cc;
      if (c != r) {
        out[6 * c + r] += a;
        out[6 * (3 + c) + 3 + r] += cc;
      }
    }
  }
}

/* D (n x n) := (D + Dᵀ) / 2, against round-off. */
static inline void symmetrise(double *D, int n) {
  for (int k = 0; k < n; k++)
    for (int l = 0; l < k; l++) D[n * k + l] = D[n * l + k] = 0.5 * (D[n * k + l] + D[n * l + k]);
}

/* x = Dinv y (n x n row-major, n <= 6). */
static inline void dinv_times(double *x, const double *Dinv, const double *y, int n) {
  for (int k = 0; k < n; k++) {
    double s = 0;
    for (int l = 0; l < n; l++) s += Dinv[n * k + l] * y[l];
    x[k] = s;
  }
}

/* Inverse of a symmetric positive definite n x n matrix (n <= 6) by Cholesky.
 * Returns 0, or 1 when A is not positive definite. */
int ks_jtree_spd_inverse(double *Ainv, const double *A, int n) {
  double L[36], Linv[36];
  double scale = 0;
  for (int i = 0; i < n; i++) scale = fmax(scale, fabs(A[n * i + i]));
  for (int i = 0; i < n; i++)
    for (int j = 0; j <= i; j++) {
      double s = A[n * i + j];
      for (int k = 0; k < j; k++) s -= L[n * i + k] * L[n * j + k];
      if (i == j) {
        if (!(s > 1e-14 * scale) || !(scale > 0)) return 1;
        L[n * i + i] = sqrt(s);
      } else {
        L[n * i + j] = s / L[n * j + j];
      }
    }
  for (int c = 0; c < n; c++) /* Linv lower triangular, column by column */
    for (int i = 0; i < n; i++) {
      if (i < c) { Linv[n * i + c] = 0; continue; }
      double s = i == c ? 1.0 : 0.0;
      for (int k = c; k < i; k++) s -= L[n * i + k] * Linv[n * k + c];
      Linv[n * i + c] = s / L[n * i + i];
    }
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) {
      double s = 0;
      for (int k = i > j ? i : j; k < n; k++) s += Linv[n * k + i] * Linv[n * k + j];
      Ainv[n * i + j] = s;
    }
  return 0;
}

/* Shift a planar inertia (row-major 3x3, at point B) to point A, B − A = d, and
 * add it to out: out += Xᵀ I X, X e0 = (1, −d₁, d₀) (ω × d), X e1 = e1, X e2 = e2. */
void ks_jtree_planar_shift_add(double out[9], const double I[9], const double d[2]) {
  double y0 = I[0] - I[1] * d[1] + I[2] * d[0];
  double y1 = I[3] - I[4] * d[1] + I[5] * d[0];
  double y2 = I[6] - I[7] * d[1] + I[8] * d[0];
  out[0] += y0 - d[1] * y1 + d[0] * y2;
  out[1] += y1;
  out[3] += y1;
  out[2] += y2;
  out[6] += y2;
  out[4] += I[4];
  out[5] += I[5];
  out[7] += I[5];
  out[8] += I[8];
}

/* Planar articulated-body inertias from the leaves in (as the 3-D ones, 3x3). */
static int planar_factor(ks_jtree *T) {
  const ks_model *m = T->m;
  int n = T->n;
  memcpy(T->pl.Sf, T->pl.S, sizeof(double) * 9 * (size_t)n);
  memcpy(T->pl.rf, T->pl.r, sizeof(double) * 2 * (size_t)n);
  for (int i = 0; i < n; i++) {
    int pi = T->node_parent[i];
    double *IA = T->pl.IA + 9 * i, mass = m->body_mass[T->node_body[i]];
    IA[0] = T->pl.Inn[i];
    IA[1] = IA[2] = IA[3] = IA[5] = IA[6] = IA[7] = 0;
    IA[4] = IA[8] = mass;
    for (int a = 0; a < 2; a++) T->pl.dpar[2 * i + a] = pi >= 0 ? T->pl.r[2 * i + a] - T->pl.r[2 * pi + a] : 0;
  }
  for (int i = n - 1; i >= 0; i--) {
    int nu = T->node_nu[i], pi = T->node_parent[i];
    const double *IA = T->pl.IA + 9 * i, *S = T->pl.Sf + 9 * i;
    double *U = T->pl.U + 9 * i, *Dinv = T->pl.Dinv + 9 * i, Ia[9], D[9];
    for (int k = 0; k < nu; k++)
      for (int r = 0; r < 3; r++) U[3 * k + r] = IA[3 * r] * S[3 * k] + IA[3 * r + 1] * S[3 * k + 1] + IA[3 * r + 2] * S[3 * k + 2];
    if (nu == 1) { /* one scalar pivot, positive in exact arithmetic (as the 3-D one) */
      double dd = S[0] * U[0] + S[1] * U[1] + S[2] * U[2];
      if (!(dd > 0) || !isfinite(dd)) return KS_ERR_SINGULAR;
      Dinv[0] = 1.0 / dd;
      if (pi < 0) continue;
      for (int r = 0; r < 3; r++) {
        double ur = U[r] * Dinv[0];
        for (int c = 0; c < 3; c++) Ia[3 * r + c] = IA[3 * r + c] - ur * U[c];
      }
      ks_jtree_planar_shift_add(T->pl.IA + 9 * pi, Ia, T->pl.dpar + 2 * i);
      continue;
    }
    for (int k = 0; k < nu; k++)
      for (int l = 0; l < nu; l++) D[nu * k + l] = S[3 * k] * U[3 * l] + S[3 * k + 1] * U[3 * l + 1] + S[3 * k + 2] * U[3 * l + 2];
    symmetrise(D, nu);
    if (nu > 0 && ks_jtree_spd_inverse(Dinv, D, nu)) return KS_ERR_SINGULAR;
    if (pi < 0) continue;
    memcpy(Ia, IA, sizeof Ia);
    for (int r = 0; r < 3; r++) /* Ia −= U D⁻¹ Uᵀ */
      for (int c = 0; c < 3; c++) {
        double s = 0;
        for (int k = 0; k < nu; k++)
          for (int l = 0; l < nu; l++) s += U[3 * k + r] * Dinv[nu * k + l] * U[3 * l + c];
        Ia[3 * r + c] -= s;
      }
    ks_jtree_planar_shift_add(T->pl.IA + 9 * pi, Ia, T->pl.dpar + 2 * i);
  }
  T->nfactor++;
  return 0;
}

/* Node i's spatial inertia at its mass centre in world axes (row-major 6x6), at the current poses. */
void ks_jtree_body_inertia(const ks_jtree *T, int i, double IA[36]) {
  int b = T->node_body[i];
  const double *R = T->xR + 9 * i, *Ib = T->m->body_inertia + 9 * b;
  double Iw[9], t[9], mass = T->m->body_mass[b];
  if (T->node_idiag[i]) {
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++) t[3 * r + c] = R[3 * r + c] * Ib[4 * c];
  } else {
    m3_mul(t, R, Ib);
  }
  m3_mult(Iw, t, R);
  memset(IA, 0, 36 * sizeof(double));
  for (int r = 0; r < 3; r++) {
    for (int c = 0; c < 3; c++) IA[6 * r + c] = Iw[3 * r + c];
    IA[6 * (3 + r) + 3 + r] = mass;
  }
}

/* Articulated-body inertias from the leaves in: IA, U = IA S, D⁻¹ = (Sᵀ U)⁻¹. */
int ks_jtree_factor(ks_jtree *T) {
  int n = T->n;
  for (int i = 0; i < n; i++) {
    const double *src = T->S + 36 * i;
    double *dst = T->Sf + 36 * i;
    for (int k = 0, e = 6 * T->node_nu[i]; k < e; k++) dst[k] = src[k];
  }
  memcpy(T->xrf, T->xr, sizeof(double) * 3 * (size_t)n);
  if (T->planar) return planar_factor(T);
  for (int i = 0; i < n; i++) {
    int pi = T->node_parent[i];
    ks_jtree_body_inertia(T, i, T->IA + 36 * i);
    for (int a = 0; a < 3; a++)
      T->dpar[3 * i + a] = pi >= 0 ? T->xr[3 * i + a] - T->xr[3 * pi + a] : 0;
  }
  for (int i = n - 1; i >= 0; i--) {
    int nu = T->node_nu[i], pi = T->node_parent[i];
    double *IA = T->IA + 36 * i, *U = T->U + 36 * i, *Dinv = T->Dinv + 36 * i;
    const double *S = T->Sf + 36 * i;
    double Ia[36], D[36];
    if (nu == 1) {
      const double s0 = S[0], s1 = S[1], s2 = S[2], s3 = S[3], s4 = S[4], s5 = S[5];
      double dd = 0;
      for (int r = 0; r < 6; r++) {
        const double *row = IA + 6 * r;
        double v = row[0] * s0 + row[1] * s1 + row[2] * s2 + row[3] * s3 + row[4] * s4 + row[5] * s5;
        U[r] = v;
      }
      dd = s0 * U[0] + s1 * U[1] + s2 * U[2] + s3 * U[3] + s4 * U[4] + s5 * U[5];
      D[0] = dd;
    } else
    for (int k = 0; k < nu; k++)
      for (int r = 0; r < 6; r++) {
        double s = 0;
        for (int c = 0; c < 6; c++) s += IA[6 * r + c] * S[6 * k + c];
        U[6 * k + r] = s;
      }
    if (nu != 1)
    for (int k = 0; k < nu; k++)
      for (int l = 0; l < nu; l++) {
        double s = 0;
        for (int r = 0; r < 6; r++) s += S[6 * k + r] * U[6 * l + r];
        D[nu * k + l] = s;
      }
    if (nu == 1) { /* the common case: one scalar pivot. In exact arithmetic D >= Sᵀ I_body S > 0
                      (bodies have mass); IA itself may be 1e14 times larger in the directions
                      no joint frees (a straight chain of 10^5 rods about its normal), so
                      only positivity is tested */
      if (!(D[0] > 0) || !isfinite(D[0])) return KS_ERR_SINGULAR;
      Dinv[0] = 1.0 / D[0];
      if (pi < 0) continue;
      for (int r = 0; r < 3; r++) { /* the blocks inertia_shift_add reads: rows 0-2, and 3-5 x 3-5 */
        double ur = U[r] * Dinv[0], ul = U[3 + r] * Dinv[0];
        for (int c = 0; c < 6; c++) Ia[6 * r + c] = IA[6 * r + c] - ur * U[c];
        for (int c = 3; c < 6; c++) Ia[6 * (3 + r) + c] = IA[6 * (3 + r) + c] - ul * U[c];
      }
      ks_jtree_inertia_shift_add(T->IA + 36 * pi, Ia, T->dpar + 3 * i);
      continue;
    }
    symmetrise(D, nu);
    if (nu > 0 && ks_jtree_spd_inverse(Dinv, D, nu)) return KS_ERR_SINGULAR;
    if (pi < 0) continue;
    memcpy(Ia, IA, sizeof Ia);
    if (nu > 0) {
      double UD[36]; /* U Dinv: 6 x nu, column l at 6l */
      for (int l = 0; l < nu; l++)
        for (int r = 0; r < 6; r++) {
          double s = 0;
          for (int k = 0; k < nu; k++) s += U[6 * k + r] * Dinv[nu * k + l];
          UD[6 * l + r] = s;
        }
      for (int r = 0; r < 6; r++)
        for (int c = 0; c < 6; c++) {
          double s = 0;
          for (int l = 0; l < nu; l++) s += UD[6 * l + r] * U[6 * l + c];
          Ia[6 * r + c] -= s;
        }
    }
    ks_jtree_inertia_shift_add(T->IA + 36 * pi, Ia, T->dpar + 3 * i);
  }
  T->nfactor++;
  return 0;
}

/* Planar x = M⁻¹ tau (as the 3-D sweeps, 3 components). */
static void planar_solve(ks_jtree *T, const double *tau, double *x) {
  int n = T->n;
  double *ut = T->tmpu;
  for (int i = n - 1; i >= 0; i--) { /* pb is all zero on entry, as the 3-D one */
    int nu = T->node_nu[i], pi = T->node_parent[i], o = T->node_uadr[i];
    const double *S = T->pl.Sf + 9 * i, *U = T->pl.U + 9 * i, *Dinv = T->pl.Dinv + 9 * i, *d = T->pl.dpar + 2 * i;
    double *p = T->pl.pb + 3 * i, pa[3] = {p[0], p[1], p[2]};
    p[0] = p[1] = p[2] = 0;
    for (int k = 0; k < nu; k++) ut[o + k] = tau[o + k] - (S[3 * k] * pa[0] + S[3 * k + 1] * pa[1] + S[3 * k + 2] * pa[2]);
    if (pi < 0) continue;
    for (int l = 0; l < nu; l++) {
      double c = 0;
      for (int k = 0; k < nu; k++) c += Dinv[nu * l + k] * ut[o + k];
      for (int r = 0; r < 3; r++) pa[r] += U[3 * l + r] * c;
    }
    double *pp = T->pl.pb + 3 * pi;
    pp[0] += pa[0] + d[0] * pa[2] - d[1] * pa[1];
    pp[1] += pa[1];
    pp[2] += pa[2];
  }
  for (int i = 0; i < n; i++) {
    int nu = T->node_nu[i], pi = T->node_parent[i], o = T->node_uadr[i];
    const double *S = T->pl.Sf + 9 * i, *U = T->pl.U + 9 * i, *Dinv = T->pl.Dinv + 9 * i, *d = T->pl.dpar + 2 * i;
    double *a = T->pl.acc + 3 * i, y[3], xi[3];
    if (pi >= 0) {
      const double *ap = T->pl.acc + 3 * pi;
      a[0] = ap[0];
      a[1] = ap[1] - ap[0] * d[1];
      a[2] = ap[2] + ap[0] * d[0];
    } else {
      a[0] = a[1] = a[2] = 0;
    }
    for (int k = 0; k < nu; k++) y[k] = ut[o + k] - (U[3 * k] * a[0] + U[3 * k + 1] * a[1] + U[3 * k + 2] * a[2]);
    dinv_times(xi, Dinv, y, nu);
    for (int k = 0; k < nu; k++) {
      x[o + k] = xi[k];
      for (int r = 0; r < 3; r++) a[r] += S[3 * k + r] * xi[k];
    }
  }
  T->nsolve++;
}

/* x = M⁻¹ tau by the two sweeps of the articulated-body algorithm at rest. */
void ks_jtree_solve(ks_jtree *T, const double *tau, double *x) {
  if (T->planar) {
    planar_solve(T, tau, x);
    return;
  }
  int n = T->n;
  double *ut = T->tmpu;
  /* pb is all zero on entry: calloc'd, and each node's is cleared below once read */
  for (int i = n - 1; i >= 0; i--) {
    int nu = T->node_nu[i], pi = T->node_parent[i], o = T->node_uadr[i];
    const double *S = T->Sf + 36 * i, *U = T->U + 36 * i, *Dinv = T->Dinv + 36 * i;
    double *p = T->pb + 6 * i, pa[6];
    if (nu == 1) {
      const double *s = S;
      double u0 = tau[o] - (s[0] * p[0] + s[1] * p[1] + s[2] * p[2] + s[3] * p[3] + s[4] * p[4] + s[5] * p[5]);
      ut[o] = u0;
      if (pi < 0) {
        for (int r = 0; r < 6; r++) p[r] = 0;
        continue;
      }
      double c = Dinv[0] * u0, *pp = T->pb + 6 * pi;
      for (int r = 0; r < 6; r++) {
        pa[r] = p[r] + U[r] * c;
        p[r] = 0;
      }
      v3_cross_add(pp, T->dpar + 3 * i, pa + 3);
      for (int r = 0; r < 6; r++) pp[r] += pa[r];
      continue;
    }
    for (int k = 0; k < nu; k++) {
      const double *s = S + 6 * k;
      ut[o + k] = tau[o + k] - (s[0] * p[0] + s[1] * p[1] + s[2] * p[2] + s[3] * p[3] + s[4] * p[4] + s[5] * p[5]);
    }
    memcpy(pa, p, sizeof pa);
    for (int r = 0; r < 6; r++) p[r] = 0;
    if (pi < 0) continue;
    for (int l = 0; l < nu; l++) {
      double c = 0;
      for (int k = 0; k < nu; k++) c += Dinv[nu * l + k] * ut[o + k];
      for (int r = 0; r < 6; r++) pa[r] += U[6 * l + r] * c;
    }
    double *pp = T->pb + 6 * pi;
    v3_cross_add(pp, T->dpar + 3 * i, pa + 3);
    for (int r = 0; r < 6; r++) pp[r] += pa[r];
  }
  for (int i = 0; i < n; i++) {
    int nu = T->node_nu[i], pi = T->node_parent[i], o = T->node_uadr[i];
    const double *S = T->Sf + 36 * i, *U = T->U + 36 * i, *Dinv = T->Dinv + 36 * i;
    double *a = T->acc + 6 * i;
    if (pi >= 0) {
      const double *ap = T->acc + 6 * pi;
      memcpy(a, ap, 6 * sizeof(double));
      v3_cross_add(a + 3, ap, T->dpar + 3 * i);
    } else {
      memset(a, 0, 6 * sizeof(double));
    }
    double y[6], xi[6];
    if (nu == 1) {
      double x0 = Dinv[0] * (ut[o] - (U[0] * a[0] + U[1] * a[1] + U[2] * a[2] + U[3] * a[3] + U[4] * a[4] + U[5] * a[5]));
      x[o] = x0;
      for (int r = 0; r < 6; r++) a[r] += S[r] * x0;
      continue;
    }
    for (int k = 0; k < nu; k++) {
      const double *Uk = U + 6 * k;
      y[k] = ut[o + k] - (Uk[0] * a[0] + Uk[1] * a[1] + Uk[2] * a[2] + Uk[3] * a[3] + Uk[4] * a[4] + Uk[5] * a[5]);
    }
    dinv_times(xi, Dinv, y, nu);
    for (int k = 0; k < nu; k++) {
      x[o + k] = xi[k];
      for (int r = 0; r < 6; r++) a[r] += S[6 * k + r] * xi[k];
    }
  }
  T->nsolve++;
}

/* Point velocity J_x u by the path from body b to its root. */
void ks_jtree_point_velocity_f(const ks_jtree *T, int b, const double x[3], const double *u, double v[3]) {
  v[0] = v[1] = v[2] = 0;
  if (T->planar) {
    const double *e1 = T->pl.e1, *e2 = T->pl.e2;
    double x0 = v3_dot(e1, x), x1 = v3_dot(e2, x), v0 = 0, v1 = 0;
    for (int i = b >= 0 ? T->body_node[b] : -1; i >= 0; i = T->node_parent[i]) {
      const double *S = T->pl.Sf + 9 * i, *ui = u + T->node_uadr[i];
      double tw[3] = {0, 0, 0};
      for (int k = 0; k < T->node_nu[i]; k++)
        for (int r = 0; r < 3; r++) tw[r] += S[3 * k + r] * ui[k];
      v0 += tw[1] - tw[0] * (x1 - T->pl.rf[2 * i + 1]);
      v1 += tw[2] + tw[0] * (x0 - T->pl.rf[2 * i]);
    }
    for (int a = 0; a < 3; a++) v[a] = v0 * e1[a] + v1 * e2[a];
    return;
  }
  for (int i = b >= 0 ? T->body_node[b] : -1; i >= 0; i = T->node_parent[i]) {
    const double *S = T->Sf + 36 * i, *ui = u + T->node_uadr[i];
    double tw[6] = {0, 0, 0, 0, 0, 0}, arm[3];
    for (int k = 0; k < T->node_nu[i]; k++)
      for (int r = 0; r < 6; r++) tw[r] += S[6 * k + r] * ui[k];
    for (int a = 0; a < 3; a++) {
      arm[a] = x[a] - T->xrf[3 * i + a];
      v[a] += tw[3 + a];
    }
    v3_cross_add(v, tw, arm);
  }
}

/* Body angular velocity by the path from body b to its root. */
void ks_jtree_body_omega_f(const ks_jtree *T, int b, const double *u, double w[3]) {
  w[0] = w[1] = w[2] = 0;
  if (T->planar) {
    double wn = 0;
    for (int i = b >= 0 ? T->body_node[b] : -1; i >= 0; i = T->node_parent[i])
      for (int k = 0; k < T->node_nu[i]; k++) wn += T->pl.Sf[9 * i + 3 * k] * u[T->node_uadr[i] + k];
    for (int a = 0; a < 3; a++) w[a] = wn * T->pl.n[a];
    return;
  }
  for (int i = b >= 0 ? T->body_node[b] : -1; i >= 0; i = T->node_parent[i]) {
    const double *S = T->Sf + 36 * i, *ui = u + T->node_uadr[i];
    for (int k = 0; k < T->node_nu[i]; k++)
      for (int a = 0; a < 3; a++) w[a] += S[6 * k + a] * ui[k];
  }
}

/* tau += J_xᵀ F by the path from body b to its root. */
void ks_jtree_point_force_f(const ks_jtree *T, int b, const double x[3], const double F[3], double *tau) {
  if (T->planar) {
    const double *e1 = T->pl.e1, *e2 = T->pl.e2;
    double x0 = v3_dot(e1, x), x1 = v3_dot(e2, x), F0 = v3_dot(e1, F), F1 = v3_dot(e2, F);
    for (int i = b >= 0 ? T->body_node[b] : -1; i >= 0; i = T->node_parent[i]) {
      const double *S = T->pl.Sf + 9 * i;
      double W0 = (x0 - T->pl.rf[2 * i]) * F1 - (x1 - T->pl.rf[2 * i + 1]) * F0;
      double *ti = tau + T->node_uadr[i];
      for (int k = 0; k < T->node_nu[i]; k++) ti[k] += S[3 * k] * W0 + S[3 * k + 1] * F0 + S[3 * k + 2] * F1;
    }
    return;
  }
  for (int i = b >= 0 ? T->body_node[b] : -1; i >= 0; i = T->node_parent[i]) {
    const double *S = T->Sf + 36 * i;
    double W[6], arm[3];
    for (int a = 0; a < 3; a++) arm[a] = x[a] - T->xrf[3 * i + a];
    v3_cross(W, arm, F);
    memcpy(W + 3, F, 3 * sizeof(double));
    double *ti = tau + T->node_uadr[i];
    for (int k = 0; k < T->node_nu[i]; k++) {
      const double *c = S + 6 * k;
      ti[k] += c[0] * W[0] + c[1] * W[1] + c[2] * W[2] + c[3] * W[3] + c[4] * W[4] + c[5] * W[5];
    }
  }
}

/* Whether the kinematics are those at q (and, u not NULL, the twists those at u). */
int ks_jtree_at(const ks_jtree *T, const double *q, const double *u) {
  if (!T->have_pos || (T->nq > 0 && memcmp(T->qpos, q, sizeof(double) * (size_t)T->nq))) return 0;
  return !u || (T->have_vel && (T->nu == 0 || !memcmp(T->uvel, u, sizeof(double) * (size_t)T->nu)));
}

/* Forward dynamics: ud = −M⁻¹ (C − f), then the loads of that motion. */
int ks_jtree_forward_dynamics(ks_jtree *T, double t, const double *q, const double *u, double *ud) {
  int same_q = ks_jtree_at(T, q, NULL); /* as after an output's maximal state */
  if (!same_q) ks_jtree_positions(T, q);
  if (!same_q || !ks_jtree_at(T, q, u)) ks_jtree_velocities(T, q, u);
  ks_jtree_applied(T, t);
  memset(ud, 0, sizeof(double) * (size_t)T->nu);
  double *bias = T->tmpu; /* reused: the solve copies what it needs first */
  ks_jtree_inverse_dynamics(T, q, u, ud, ud);
  if (ks_jtree_factor(T)) return KS_ERR_SINGULAR;
  for (int k = 0; k < T->nu; k++) ud[k] = -ud[k];
  ks_jtree_solve(T, ud, ud);
  if (T->planar) planar_accelerations(T, u, ud); /* the loads wait for ks_jtree_loads */
  else ks_jtree_inverse_dynamics(T, q, u, ud, bias);
  return 0;
}

/* Load of node i's joint on its (scene) child body, moment about the child frame origin. */
void ks_jtree_joint_load(const ks_jtree *T, int i, double F[3], double M[3]) {
  const double *W = T->wsub + 6 * i, *r = T->xr + 3 * i, *oC = T->oC + 3 * i;
  double arm[3], mo[3];
  for (int a = 0; a < 3; a++) arm[a] = r[a] - oC[a];
  v3_cross(mo, arm, W + 3);
  double sg = T->node_rev[i] ? -1.0 : 1.0; /* reversed: W acts on the joint's parent body */
  for (int a = 0; a < 3; a++) {
    F[a] = sg * W[3 + a];
    M[a] = sg * (W[a] + mo[a]);
  }
}

/* q̇ = K(q) u. */
void ks_jtree_qdot(const ks_jtree *T, const double *q, const double *u, double *qdot) {
  if (T->qdot_identity) { /* no quaternions: q̇ = u entry for entry */
    memcpy(qdot, u, sizeof(double) * (size_t)T->nu);
    return;
  }
  for (int i = 0; i < T->n; i++) {
    int oq = T->node_qadr[i], ou = T->node_uadr[i], nl = T->node_nlin[i];
    for (int k = 0; k < nl; k++) qdot[oq + k] = u[ou + k];
    if (T->node_quat[i] < 0) continue;
    const double *p = q + oq + nl, *w = u + ou + nl;
    double G[12];
    ks_quat_gmat(G, p);
    for (int a = 0; a < 4; a++) qdot[oq + nl + a] = 0.5 * (G[a] * w[0] + G[4 + a] * w[1] + G[8 + a] * w[2]);
  }
}
