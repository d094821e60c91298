/* The IDA Newton matrix ∂F/∂y + c_j ∂F/∂ẏ of the GGL residual, analytic.
 *
 * Quaternions. A body's rotation is R = R(p/|p|). A change δp turns the body
 * by δθ = E(p) δp (body axes), E(p) = 2 G(p) / |p|²; in world axes by
 * δθ_w = R E δp. This is exact at any |p|: δ(p/|p|) = (I − p̂p̂ᵀ) δp / |p| and
 * G(p) p = 0, so the radial direction turns nothing (R(p/|p|) does not change
 * when p is scaled), as the column differences of the residual see it; at
 * |p| = 1 it is the tangent-space form 2 G(p). A vector a fixed in the body
 * changes by δθ_w × a, a body-axes coefficient Rᵀc by Rᵀ(δc − δθ_w × c).
 *
 * Rows. Each primitive is written with world vectors: parent axis e, child
 * axis f, frame origins from their mass centres ρP, ρC, d = p_C − p_P, and its
 * speed coefficients J = (lin, Rᵀ ang) of each side. Along each coordinate
 * of its two bodies (3 or 7 each) the change of lin and ang follows by the
 * product rule through the primitive's cross products (forward mode, one
 * tangent per coordinate; a move changes only d), and ∂J_ω = Rᵀ(δang − δθ_w ×
 * ang) on the turned side. From these, per coordinate,
 *   ∂F_λ/∂q = ∂J v = δlin·v + (δang − δθ_w × ang)·ω_world   (each row)
 *   ∂F_v/∂q = −∂(Σ λ J)                                   (−Jᵀλ)
 *   ∂F_q/∂q = −∂(Σ μ J_v) ; −2 G(p)ᵀ ∂(Σ μ J_ω)           (−J_vᵀμ, −2 G(p)ᵀ J_ωᵀμ)
 * with the λ- and μ-weighted sums over the joint's rows taken in world axes
 * and mapped by Rᵀ once. G(p)ᵀx is linear in p: per rigid body, with x = ω
 * and x = Σ J_ωᵀμ, its derivative H(x) gives −½ H(ω) − 2 H(Σ J_ωᵀμ)
 * − 2 μ_quat I on the quaternion rows. ∂φ/∂p = J_ω E(p).
 *
 * Forces. Springs (with damping) and joint torques are differentiated the
 * same way along the coordinates and, for springs, the speeds of their bodies;
 * the gyroscopic term by ∂(ω × Iω)/∂ω = [ω]× I − [Iω]×.
 *
 * A row switched off by the rank monitor (e->row_on[a] == 0) has F_λ = λ,
 * F_μ = μ and no other term.
 *
 * Each joint, spring and body fills a small dense block that is scattered
 * into the pattern with one search per column and body block (rows of a body
 * are contiguous within a column). */
#include "engine/maximal/newton_analytic.h"

#include <math.h>
#include <string.h>

#include "model/kinematics.h"
#include "base/spatial.h"

#define MAXROW 6 /* rows of one joint */

static const double zero3[3] = {0, 0, 0};
static const double eye9[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

/* Local copies of the 3-vector helpers of spatial.c, inlined in the inner loops. */

/* r = a × b (r may alias neither) */
static inline void cross3(double r[3], const double a[3], const double b[3]) {
  r[0] = a[1] * b[2] - a[2] * b[1];
  r[1] = a[2] * b[0] - a[0] * b[2];
  r[2] = a[0] * b[1] - a[1] * b[0];
}

/* r = a × b + c × d */
static inline void cross2(double r[3], const double a[3], const double b[3], const double c[3],
                          const double d[3]) {
  r[0] = a[1] * b[2] - a[2] * b[1] + c[1] * d[2] - c[2] * d[1];
  r[1] = a[2] * b[0] - a[0] * b[2] + c[2] * d[0] - c[0] * d[2];
  r[2] = a[0] * b[1] - a[1] * b[0] + c[0] * d[1] - c[1] * d[0];
}

/* a · b */
static inline double dot3(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* r += s a */
static inline void addscl3(double r[3], const double a[3], double s) {
  r[0] += s * a[0]; r[1] += s * a[1]; r[2] += s * a[2];
}

/* r = Mᵀ a (M row-major 3 x 3) */
static inline void tmulvec(double r[3], const double M[9], const double a[3]) {
  r[0] = M[0] * a[0] + M[3] * a[1] + M[6] * a[2];
  r[1] = M[1] * a[0] + M[4] * a[1] + M[7] * a[2];
  r[2] = M[2] * a[0] + M[5] * a[1] + M[8] * a[2];
}

/* One body as seen by a row, spring or torque: its unknowns and how its quaternion turns it. */
typedef struct {
  int b;               /* body, -1 ground */
  int rigid;           /* 1: has a quaternion */
  int nq, nv;          /* coordinates (0, 3, 7) and speeds (0, 3, 6) */
  int64_t q0, v0;      /* first coordinate and first speed in y */
  const double *r, *R; /* mass centre and rotation (ground: origin, identity) */
  const double *v;     /* speeds in y (v world, ω body); NULL for the ground */
  double G[12];        /* G(p) (3 x 4) */
  double E[12];        /* body-axes turn per unit change of each quaternion component: 2 G(p) / |p|² */
  double Ew[12];       /* the same in world axes: R E */
} body_side;

/* The unknowns and quaternion maps of body b (-1: ground) at y (poses in e). */
static void side_init(body_side *s, const ks_maximal *e, const double *y, int b) {
  const ks_model *m = e->m;
  memset(s, 0, sizeof *s);
  s->b = b;
  s->r = zero3;
  s->R = eye9;
  if (b < 0) return;
  s->rigid = !m->body_particle[b];
  s->nq = s->rigid ? 7 : 3;
  s->nv = s->rigid ? 6 : 3;
  s->q0 = m->body_qadr[b];
  s->v0 = e->off_v + m->body_vadr[b];
  s->r = e->xpos + 3 * b;
  s->R = e->xmat + 9 * b;
  s->v = y + s->v0;
  if (!s->rigid) return;
  const double *p = y + s->q0 + 3;
  double n2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3];
  ks_quat_gmat(s->G, p);
  for (int i = 0; i < 12; i++) s->E[i] = n2 > 0 ? 2 * s->G[i] / n2 : 0;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 4; j++)
      s->Ew[4 * i + j] = s->R[3 * i] * s->E[j] + s->R[3 * i + 1] * s->E[4 + j] + s->R[3 * i + 2] * s->E[8 + j];
}

/* Move dr and turn dth (world) of side s per unit change of its coordinate k. */
static void coord_direction(const body_side *s, int k, double dr[3], double dth[3]) {
  for (int i = 0; i < 3; i++) dr[i] = dth[i] = 0;
  if (k < 3)
    dr[k] = 1;
  else
    for (int i = 0; i < 3; i++) dth[i] = s->Ew[4 * i + k - 3];
}

/* H(x) (4 x 4, row-major) = ∂(G(p)ᵀ x)/∂p; G(p)ᵀx is linear in p. */
static void quat_hmat(double H[16], const double x[3]) {
  H[0] = 0;     H[1] = -x[0]; H[2] = -x[1]; H[3] = -x[2];
  H[4] = x[0];  H[5] = 0;     H[6] = x[2];  H[7] = -x[1];
  H[8] = x[1];  H[9] = -x[2]; H[10] = 0;    H[11] = x[0];
  H[12] = x[2]; H[13] = x[1]; H[14] = -x[0]; H[15] = 0;
}

/* Position of (row, col) in the pattern, -1 if absent, searching the sorted
 * column from position from on (from the column's start when from is not
 * before the row): a few steps forward, then bisection. */
static int64_t seek(const ks_csc *A, int64_t col, int64_t row, int64_t from) {
  int64_t beg = A->colptr[col], end = A->colptr[col + 1];
  if (from < beg || from > end || (from > beg && A->rowind[from - 1] >= row)) from = beg;
  for (int s = 0; s < 8 && from < end; s++, from++) {
    if (A->rowind[from] == row) return from;
    if (A->rowind[from] > row) return -1;
  }
  int64_t lo = from, hi = end - 1;
  while (lo <= hi) {
    int64_t mid = lo + (hi - lo) / 2;
    if (A->rowind[mid] == row) return mid;
    if (A->rowind[mid] < row) lo = mid + 1; else hi = mid - 1;
  }
  return -1;
}

/* val(row0 + k, col) += x[k * stride] for k < n. The rows of a block follow
 * each other in the sorted column, so one search finds them all; hint (in/out,
 * may be NULL) is the position after the previous block written in this
 * column, where the search starts (blocks are written in row order). An entry
 * outside the pattern is skipped (the tests check that the pattern holds
 * every nonzero). */
static void add_column(const ks_csc *A, double *val, int64_t col, int64_t row0, int n, const double *x,
                       int stride, int64_t *hint) {
  if (n <= 0) return;
  int64_t end = A->colptr[col + 1], p = hint ? *hint : -1, from = p;
  for (int k = 0; k < n; k++) {
    if (p < 0 || p >= end || A->rowind[p] != row0 + k) p = seek(A, col, row0 + k, from);
    if (p < 0) continue;
    val[p++] += x[k * stride];
    from = p;
  }
  if (hint) *hint = from;
}

/* ------------------------------------------------------------------ rows */

/* A row's world geometry at the current poses. */
typedef struct {
  int kind;
  double L;                /* distance rows: link length */
  double e[3], f[3];       /* the row's parent-frame axis and child-frame axis */
  double rhoP[3], rhoC[3]; /* frame origins from their bodies' mass centres */
  double w[3];             /* child frame origin from the parent's mass centre */
  double d[3];             /* child frame origin from the parent frame origin */
  double ang[2][3];        /* angular coefficients of parent and child (world) */
} row_geom;

/* Geometry of row r from the joint's frames (pP, FP), (pC, FC) and its two sides S. */
static void row_geometry(const ks_model *m, int r, const double pP[3], const double FP[9],
                         const double pC[3], const double FC[9], const body_side S[2], row_geom *g) {
  int i = m->row_axis[2 * r], k = m->row_axis[2 * r + 1];
  g->kind = m->row_kind[r];
  g->L = m->joint_length[m->row_joint[r]];
  g->e[0] = FP[i]; g->e[1] = FP[3 + i]; g->e[2] = FP[6 + i];
  g->f[0] = FC[k]; g->f[1] = FC[3 + k]; g->f[2] = FC[6 + k];
  ks_vec3_sub(g->rhoP, pP, S[0].r);
  ks_vec3_sub(g->rhoC, pC, S[1].r);
  ks_vec3_sub(g->w, pC, S[0].r);
  ks_vec3_sub(g->d, pC, pP);
  switch (g->kind) {
    case KS_ROW_TRANSLATION: /* (p_C − p_P)·e: lin ∓e, ang ρC × e and e × w */
      cross3(g->ang[1], g->rhoC, g->e);
      cross3(g->ang[0], g->e, g->w);
      break;
    case KS_ROW_ANGULAR: /* e·f: ang f × e and e × f */
      cross3(g->ang[1], g->f, g->e);
      cross3(g->ang[0], g->e, g->f);
      break;
    default: /* (|d|² − L²)/2L: lin ±d/L, ang ρC × d/L and −ρP × d/L */
      cross3(g->ang[1], g->rhoC, g->d);
      ks_vec3_scale(g->ang[1], g->ang[1], 1 / g->L);
      cross3(g->ang[0], g->rhoP, g->d);
      ks_vec3_scale(g->ang[0], g->ang[0], -1 / g->L);
      break;
  }
}

/* Change of the world coefficients lin, ang of both sides of a row when side
 * X moves by dr (turn 0) or turns by dth (world; turn 1). */
static void row_tangent(const row_geom *g, int X, int turn, const double dr[3], const double dth[3],
                        double dlin[2][3], double dang[2][3]) {
  double t[3], iL = g->kind == KS_ROW_DISTANCE ? 1 / g->L : 0;
  if (!turn) { /* a move: only the offset between the bodies changes */
    double sg = X ? 1 : -1;
    for (int i = 0; i < 3; i++) t[i] = sg * dr[i]; /* δw = δd */
    switch (g->kind) {
      case KS_ROW_TRANSLATION:
        memset(dlin, 0, 6 * sizeof(double));
        memset(dang[1], 0, 3 * sizeof(double));
        cross3(dang[0], g->e, t);
        break;
      case KS_ROW_ANGULAR:
        memset(dlin, 0, 6 * sizeof(double));
        memset(dang, 0, 6 * sizeof(double));
        break;
      default:
        for (int i = 0; i < 3; i++) {
          dlin[1][i] = t[i] * iL;
          dlin[0][i] = -t[i] * iL;
        }
        cross3(dang[1], g->rhoC, dlin[1]);
        cross3(dang[0], g->rhoP, dlin[0]);
        break;
    }
    return;
  }
  double de[3] = {0, 0, 0}, df[3] = {0, 0, 0}, drho[3];
  if (X == 0) {
    cross3(de, dth, g->e);
    cross3(drho, dth, g->rhoP);
  } else {
    cross3(df, dth, g->f);
    cross3(drho, dth, g->rhoC);
  }
  switch (g->kind) {
    case KS_ROW_TRANSLATION:
      memcpy(dlin[1], de, sizeof de);
      ks_vec3_scale(dlin[0], de, -1);
      if (X == 0) {
        cross3(dang[1], g->rhoC, de);
        cross3(dang[0], de, g->w); /* w = p_C − r_P does not change */
      } else {
        cross3(dang[1], drho, g->e);
        cross3(dang[0], g->e, drho); /* δw = δρC */
      }
      break;
    case KS_ROW_ANGULAR:
      memset(dlin, 0, 6 * sizeof(double));
      cross2(dang[1], df, g->e, g->f, de);
      ks_vec3_scale(dang[0], dang[1], -1);
      break;
    default: {
      double sg = X ? 1 : -1;
      for (int i = 0; i < 3; i++) t[i] = sg * drho[i] * iL; /* δd / L */
      memcpy(dlin[1], t, sizeof t);
      ks_vec3_scale(dlin[0], t, -1);
      /* δ(ρC × d)/L and −δ(ρP × d)/L: the turned side's ρ changes too */
      cross3(dang[1], g->rhoC, t);
      cross3(dang[0], t, g->rhoP);
      double u[3];
      cross3(u, drho, g->d);
      if (X == 1)
        for (int i = 0; i < 3; i++) dang[1][i] += u[i] * iL;
      else
        for (int i = 0; i < 3; i++) dang[0][i] -= u[i] * iL;
      break;
    }
  }
}

/* All terms of joint j's active rows: ∂F_q, ∂F_v, ∂F_λ, ∂F_μ by the two
 * bodies' coordinates, ∂F_λ/∂v = J, and the multiplier columns. */
static void joint_blocks(const ks_newton_matrix *nm, const ks_maximal *e, const double *y, int j,
                         double *val) {
  const ks_model *m = e->m;
  const ks_csc *A = &nm->A;
  int a_first = -1, nr = 0, arow[MAXROW];
  for (int r = m->joint_rowadr[j]; r < m->joint_rowadr[j] + m->joint_nrow[j] && nr < MAXROW; r++)
    if (m->row_active[r] >= 0) arow[nr++] = r;
  if (!nr) return;
  body_side S[2];
  side_init(&S[0], e, y, m->joint_parent[j]);
  side_init(&S[1], e, y, m->joint_child[j]);
  double pP[3], FP[9], pC[3], FC[9];
  ks_joint_frame(m, j, 0, e->xpos, e->xmat, pP, FP);
  ks_joint_frame(m, j, 1, e->xpos, e->xmat, pC, FC);
  /* local blocks: rows F_q, F_v of each side, F_λ and F_μ of each row;
   * columns q of each side (7 X + k), then (F_λ only) v of each side (14 + 6 X + k) */
  double Lq[2][7][14], Lv[2][6][14], Llam[MAXROW][26], Lmu[MAXROW][14];
  memset(Lq, 0, sizeof Lq);
  memset(Lv, 0, sizeof Lv);
  memset(Llam, 0, sizeof Llam);
  memset(Lmu, 0, sizeof Lmu);
  row_geom g[MAXROW];
  int on[MAXROW], consecutive = 1;
  for (int kr = 0; kr < nr; kr++) {
    int r = arow[kr], a = m->row_active[r];
    if (kr == 0) a_first = a;
    if (a != a_first + kr) consecutive = 0; /* not in a model from assembly.c: rows in order */
    on[kr] = e->row_on[a];
    if (!on[kr]) { /* switched off near a rank change: F_λ = λ, F_μ = μ */
      double one = 1;
      add_column(A, val, e->off_lam + a, e->off_lam + a, 1, &one, 1, NULL);
      add_column(A, val, e->off_mu + a, e->off_mu + a, 1, &one, 1, NULL);
      continue;
    }
    row_geometry(m, r, pP, FP, pC, FC, S, &g[kr]);
    /* ∂F_λ/∂v = J; the multiplier columns −Jᵀ (F_v) and −(J_v, 2 G(p)ᵀJ_ω)ᵀ (F_q) */
    const double *J = e->rowJ + 12 * a;
    for (int sd = 0; sd < 2; sd++) {
      if (S[sd].b < 0) continue;
      const double *Js = J + 6 * sd;
      double neg[7];
      for (int i = 0; i < S[sd].nv; i++) {
        Llam[kr][14 + 6 * sd + i] = Js[i];
        neg[i] = -Js[i];
      }
      add_column(A, val, e->off_lam + a, S[sd].v0, S[sd].nv, neg, 1, NULL);
      for (int i = 0; i < 3; i++) neg[i] = -Js[i];
      if (S[sd].rigid) {
        const double *G = S[sd].G;
        for (int i = 0; i < 4; i++) neg[3 + i] = -2 * (G[i] * Js[3] + G[4 + i] * Js[4] + G[8 + i] * Js[5]);
      }
      add_column(A, val, e->off_mu + a, S[sd].q0, S[sd].nq, neg, 1, NULL);
    }
  }
  /* world angular velocities of the sides (J_ω ω = (Rᵀ ang)·ω = ang·ω_world) */
  double omw[2][3] = {{0, 0, 0}, {0, 0, 0}};
  for (int sd = 0; sd < 2; sd++)
    if (S[sd].rigid) memcpy(omw[sd], e->xomw + 3 * S[sd].b, sizeof omw[sd]);
  /* along each coordinate: per row ∂(J v) and ∂φ; the λ- and μ-weighted sums
   * of the rows' coefficient changes (world), mapped to speed coordinates once */
  for (int X = 0; X < 2; X++) {
    for (int k = 0; k < S[X].nq; k++) {
      int c = 7 * X + k, turn = k >= 3;
      double dr[3], dth[3], Wl[2][3], Wa[2][3], Ml[2][3], Ma[2][3];
      coord_direction(&S[X], k, dr, dth);
      memset(Wl, 0, sizeof Wl);
      memset(Wa, 0, sizeof Wa);
      memset(Ml, 0, sizeof Ml);
      memset(Ma, 0, sizeof Ma);
      for (int kr = 0; kr < nr; kr++) {
        if (!on[kr]) continue;
        if (!turn && g[kr].kind == KS_ROW_ANGULAR) continue; /* axes do not depend on positions */
        int a = m->row_active[arow[kr]];
        const double *J = e->rowJ + 12 * a;
        double lam = y[e->off_lam + a], mu = y[e->off_mu + a];
        double dlin[2][3], dang[2][3], jv = 0;
        row_tangent(&g[kr], X, turn, dr, dth, dlin, dang);
        for (int sd = 0; sd < 2; sd++) {
          if (S[sd].b < 0) continue;
          /* ∂J_ω = Rᵀ(δang − δθ × ang) on the turned side */
          if (turn && sd == X) {
            double u[3];
            cross3(u, dth, g[kr].ang[sd]);
            ks_vec3_sub(dang[sd], dang[sd], u);
          }
          jv += dot3(dlin[sd], S[sd].v);
          if (S[sd].rigid) jv += dot3(dang[sd], omw[sd]);
          addscl3(Wl[sd], dlin[sd], lam);
          addscl3(Wa[sd], dang[sd], lam);
          addscl3(Ml[sd], dlin[sd], mu);
          addscl3(Ma[sd], dang[sd], mu);
        }
        Llam[kr][c] = jv;
        if (!turn) {
          Lmu[kr][c] = J[6 * X + k];
        } else {
          const double *E = S[X].E;
          Lmu[kr][c] = J[6 * X + 3] * E[k - 3] + J[6 * X + 4] * E[4 + k - 3] + J[6 * X + 5] * E[8 + k - 3];
        }
      }
      for (int sd = 0; sd < 2; sd++) {
        if (S[sd].b < 0) continue;
        for (int i = 0; i < 3; i++) {
          Lv[sd][i][c] = -Wl[sd][i];
          Lq[sd][i][c] = -Ml[sd][i];
        }
        if (!S[sd].rigid) continue;
        double u[3];
        tmulvec(u, S[sd].R, Wa[sd]);
        for (int i = 0; i < 3; i++) Lv[sd][3 + i][c] = -u[i];
        tmulvec(u, S[sd].R, Ma[sd]);
        const double *G = S[sd].G;
        for (int i = 0; i < 4; i++) Lq[sd][3 + i][c] = -2 * (G[i] * u[0] + G[4 + i] * u[1] + G[8 + i] * u[2]);
      }
    }
  }
  /* scatter by columns, blocks in row order (q rows, v rows, λ, μ; lower body first) */
  int lo = S[0].b >= 0 && S[1].b >= 0 && S[1].b < S[0].b ? 1 : 0, order[2] = {lo, 1 - lo};
  for (int X = 0; X < 2; X++) {
    for (int k = 0; k < S[X].nq; k++) {
      int c = 7 * X + k;
      int64_t col = S[X].q0 + k, hint = -1;
      for (int o = 0; o < 2; o++)
        add_column(A, val, col, S[order[o]].q0, S[order[o]].nq, &Lq[order[o]][0][c], 14, &hint);
      for (int o = 0; o < 2; o++)
        add_column(A, val, col, S[order[o]].v0, S[order[o]].nv, &Lv[order[o]][0][c], 14, &hint);
      if (consecutive) {
        add_column(A, val, col, e->off_lam + a_first, nr, &Llam[0][c], 26, &hint);
        add_column(A, val, col, e->off_mu + a_first, nr, &Lmu[0][c], 14, &hint);
      } else {
        for (int kr = 0; kr < nr; kr++) {
          int a = m->row_active[arow[kr]];
          add_column(A, val, col, e->off_lam + a, 1, &Llam[kr][c], 26, NULL);
          add_column(A, val, col, e->off_mu + a, 1, &Lmu[kr][c], 14, NULL);
        }
      }
    }
    for (int k = 0; k < S[X].nv; k++) {
      int c = 14 + 6 * X + k;
      int64_t col = S[X].v0 + k;
      if (consecutive) {
        add_column(A, val, col, e->off_lam + a_first, nr, &Llam[0][c], 26, NULL);
      } else {
        for (int kr = 0; kr < nr; kr++)
          add_column(A, val, col, e->off_lam + m->row_active[arow[kr]], 1, &Llam[kr][c], 26, NULL);
      }
    }
  }
}

/* ---------------------------------------------------------------- forces */

/* One end of a spring: the body and the world point, offset and motion. */
typedef struct {
  body_side s;
  double rho[3]; /* point from the mass centre (world); for a particle the body-axes offset */
  double x[3];   /* point (world) */
  double vel[3]; /* its velocity */
  double omw[3]; /* the body's angular velocity (world) */
} spring_end;

/* End of spring k on side i (0: body1, 1: body2). */
static void spring_end_init(spring_end *E, const ks_maximal *e, const double *y, int k, int i) {
  const ks_model *m = e->m;
  const double *s = m->force_point + 6 * k + 3 * i;
  side_init(&E->s, e, y, m->force_body[2 * k + i]);
  memset(E->vel, 0, sizeof E->vel);
  memset(E->omw, 0, sizeof E->omw);
  if (E->s.b < 0) {
    memset(E->rho, 0, sizeof E->rho);
    memcpy(E->x, s, sizeof E->x);
    return;
  }
  ks_mat3_mulvec(E->rho, E->s.R, s);
  ks_vec3_add(E->x, E->s.r, E->rho);
  memcpy(E->vel, E->s.v, sizeof E->vel);
  if (!E->s.rigid) return;
  double t[3];
  ks_mat3_mulvec(E->omw, E->s.R, E->s.v + 3);
  cross3(t, E->omw, E->rho);
  ks_vec3_add(E->vel, E->vel, t);
}

/* Changes of the point (dx), its velocity (dvel), its offset (drho) and the
 * turn (dth, world) of end E per unit change of its coordinate k (speed k if
 * speed). */
static void spring_direction(const spring_end *E, int speed, int k, double dx[3], double dvel[3],
                             double drho[3], double dth[3]) {
  double dom[3];
  for (int i = 0; i < 3; i++) dx[i] = dvel[i] = drho[i] = dth[i] = 0;
  if (!speed) {
    double dr[3];
    coord_direction(&E->s, k, dr, dth);
    if (k < 3) {
      memcpy(dx, dr, sizeof dr);
      return;
    }
    cross3(drho, dth, E->rho);
    memcpy(dx, drho, 3 * sizeof(double));
    cross3(dom, dth, E->omw);
    cross2(dvel, dom, E->rho, E->omw, drho);
  } else if (k < 3) {
    dvel[k] = 1;
  } else {
    const double *R = E->s.R;
    dom[0] = R[k - 3]; dom[1] = R[3 + k - 3]; dom[2] = R[6 + k - 3];
    cross3(dvel, dom, E->rho);
  }
}

/* −∂f/∂q and −∂f/∂v of spring k (with damping) into F_v of its two bodies. */
static void spring_blocks(const ks_newton_matrix *nm, const ks_maximal *e, const double *y, int k,
                          double *val) {
  const ks_model *m = e->m;
  spring_end E[2];
  spring_end_init(&E[0], e, y, k, 0);
  spring_end_init(&E[1], e, y, k, 1);
  double d[3], dv[3];
  ks_vec3_sub(d, E[1].x, E[0].x);
  ks_vec3_sub(dv, E[1].vel, E[0].vel);
  double len = ks_vec3_norm(d);
  if (len <= 0) return; /* the residual applies no force there either */
  double k_s = m->force_spring[3 * k], c_s = m->force_spring[3 * k + 1], l0 = m->force_spring[3 * k + 2];
  double sdv = dot3(d, dv);
  double T = k_s * (len - l0) + c_s * sdv / len, F[3], mom[2][3];
  ks_vec3_scale(F, d, T / len);
  for (int i = 0; i < 2; i++) cross3(mom[i], E[i].rho, F);
  /* local block: rows F_v of each end (6 i + n); columns q (7 X + k), v (14 + 6 X + k) */
  double L[12][26];
  memset(L, 0, sizeof L);
  for (int X = 0; X < 2; X++) {
    for (int speed = 0; speed < 2; speed++) {
      int n = speed ? E[X].s.nv : E[X].s.nq;
      for (int kk = 0; kk < n; kk++) {
        int c = speed ? 14 + 6 * X + kk : 7 * X + kk;
        double dx[3], dvel[3], drho[3], dth[3], dd[3], ddv[3], dF[3];
        spring_direction(&E[X], speed, kk, dx, dvel, drho, dth);
        double sg = X ? 1 : -1;
        ks_vec3_scale(dd, dx, sg);
        ks_vec3_scale(ddv, dvel, sg);
        double dlen = dot3(d, dd) / len;
        double dsdv = dot3(dd, dv) + dot3(d, ddv);
        double dT = k_s * dlen + c_s * (dsdv / len - sdv * dlen / (len * len));
        for (int i = 0; i < 3; i++) dF[i] = dd[i] * T / len + d[i] * (dT / len - T * dlen / (len * len));
        for (int i = 0; i < 2; i++) { /* end i carries +F (body1) or −F (body2) */
          if (E[i].s.b < 0) continue;
          double si = i ? -1 : 1;
          for (int n3 = 0; n3 < 3; n3++) L[6 * i + n3][c] -= si * dF[n3];
          if (!E[i].s.rigid) continue;
          double t[3], dm[3];
          cross3(t, E[i].rho, dF);
          if (i == X) {
            double u[3], w[3];
            cross3(u, drho, F);
            cross3(w, dth, mom[i]);
            for (int n3 = 0; n3 < 3; n3++) t[n3] += u[n3] - w[n3];
          }
          tmulvec(dm, E[i].s.R, t);
          for (int n3 = 0; n3 < 3; n3++) L[6 * i + 3 + n3][c] -= si * dm[n3];
        }
      }
    }
  }
  int lo = E[0].s.b >= 0 && E[1].s.b >= 0 && E[1].s.b < E[0].s.b ? 1 : 0, order[2] = {lo, 1 - lo};
  for (int X = 0; X < 2; X++) {
    for (int speed = 0; speed < 2; speed++) {
      for (int kk = 0; kk < (speed ? E[X].s.nv : E[X].s.nq); kk++) {
        int64_t col = (speed ? E[X].s.v0 : E[X].s.q0) + kk, hint = -1;
        int c = speed ? 14 + 6 * X + kk : 7 * X + kk;
        for (int o = 0; o < 2; o++) {
          const spring_end *Ei = &E[order[o]];
          add_column(&nm->A, val, col, Ei->s.v0, Ei->s.nv, &L[6 * order[o]][c], 26, &hint);
        }
      }
    }
  }
}

/* −∂f/∂q of joint torque (or force) k into F_v of the joint's two bodies. */
static void torque_blocks(const ks_newton_matrix *nm, const ks_maximal *e, const double *y, int k,
                          double *val) {
  const ks_model *m = e->m;
  int j = m->force_joint[k];
  body_side S[2];
  side_init(&S[0], e, y, m->joint_parent[j]);
  side_init(&S[1], e, y, m->joint_child[j]);
  double pP[3], FP[9], pC[3], FC[9], ax[3], rhoC[3], w[3], F[3], M[3], momC[3], momP[3];
  ks_joint_frame(m, j, 0, e->xpos, e->xmat, pP, FP);
  ks_joint_frame(m, j, 1, e->xpos, e->xmat, pC, FC);
  int is_force = ks_joint_torque_axis(m, k, FP, ax);
  double fv = m->force_value[k];
  double sF = is_force ? fv : 0, sM = is_force ? 0 : fv;
  ks_vec3_scale(F, ax, sF);
  ks_vec3_scale(M, ax, sM);
  ks_vec3_sub(rhoC, pC, S[1].r);
  ks_vec3_sub(w, pC, S[0].r);
  /* child: F at p_C and M; parent: −F at p_C and −M */
  cross3(momC, rhoC, F);
  ks_vec3_add(momC, momC, M);
  cross3(momP, w, F);
  for (int i = 0; i < 3; i++) momP[i] = -momP[i] - M[i];
  double L[12][14];
  memset(L, 0, sizeof L);
  for (int X = 0; X < 2; X++) {
    for (int kk = 0; kk < S[X].nq; kk++) {
      int c = 7 * X + kk;
      double dr[3], dth[3], dax[3] = {0, 0, 0}, drhoC[3] = {0, 0, 0}, dw[3], dF[3], dM[3], t[3], u[3];
      coord_direction(&S[X], kk, dr, dth);
      if (X == 0) cross3(dax, dth, ax);
      if (X == 1) cross3(drhoC, dth, rhoC);
      for (int i = 0; i < 3; i++) dw[i] = (X ? dr[i] + drhoC[i] : -dr[i]);
      ks_vec3_scale(dF, dax, sF);
      ks_vec3_scale(dM, dax, sM);
      if (S[1].b >= 0) {
        for (int i = 0; i < 3; i++) L[6 + i][c] -= dF[i];
        if (S[1].rigid) {
          cross2(t, drhoC, F, rhoC, dF);
          ks_vec3_add(t, t, dM);
          if (X == 1) {
            cross3(u, dth, momC);
            ks_vec3_sub(t, t, u);
          }
          tmulvec(u, S[1].R, t);
          for (int i = 0; i < 3; i++) L[9 + i][c] -= u[i];
        }
      }
      if (S[0].b >= 0) {
        for (int i = 0; i < 3; i++) L[i][c] += dF[i];
        if (S[0].rigid) {
          cross2(t, dw, F, w, dF);
          for (int i = 0; i < 3; i++) t[i] = -t[i] - dM[i];
          if (X == 0) {
            cross3(u, dth, momP);
            ks_vec3_sub(t, t, u);
          }
          tmulvec(u, S[0].R, t);
          for (int i = 0; i < 3; i++) L[3 + i][c] -= u[i];
        }
      }
    }
  }
  int lo = S[0].b >= 0 && S[1].b >= 0 && S[1].b < S[0].b ? 1 : 0, order[2] = {lo, 1 - lo};
  for (int X = 0; X < 2; X++)
    for (int kk = 0; kk < S[X].nq; kk++) {
      int64_t hint = -1;
      for (int o = 0; o < 2; o++)
        add_column(&nm->A, val, S[X].q0 + kk, S[order[o]].v0, S[order[o]].nv, &L[6 * order[o]][7 * X + kk],
                   14, &hint);
    }
}

/* ---------------------------------------------------------------- bodies */

/* Body b's own blocks: the kinematic rows (c_j, −K(q), the quaternion terms
 * −½ H(ω) − 2 H(Σ J_ωᵀμ) − 2 μ_quat I, the norm row and its multiplier) and
 * the inertia rows (c_j M + gyroscopic). tmu (nv): Σ Jᵀμ in speed coordinates. */
static void body_blocks(const ks_newton_matrix *nm, const ks_maximal *e, const double *y,
                        const double *tmu, int b, double cj, double *val) {
  const ks_model *m = e->m;
  const ks_csc *A = &nm->A;
  body_side s;
  side_init(&s, e, y, b);
  double Bqq[7][7], Bqv[7][6], Bvv[6][6];
  memset(Bqq, 0, sizeof Bqq);
  memset(Bqv, 0, sizeof Bqv);
  memset(Bvv, 0, sizeof Bvv);
  for (int i = 0; i < 3; i++) {
    Bqq[i][i] = cj;
    Bqv[i][i] = -1;
    Bvv[i][i] = cj * m->body_mass[b];
  }
  if (s.rigid) {
    const double *p = y + s.q0 + 3, *w = s.v + 3, *tw = tmu + m->body_vadr[b] + 3;
    const double *I = m->body_inertia + 9 * b;
    int64_t rq = e->off_mu + m->nrow_active + m->body_quatrow[b];
    double muq = y[rq], Hw[16], Ht[16];
    quat_hmat(Hw, w);
    quat_hmat(Ht, tw);
    for (int i = 0; i < 4; i++) {
      for (int jj = 0; jj < 4; jj++)
        Bqq[3 + i][3 + jj] = -0.5 * Hw[4 * i + jj] - 2 * Ht[4 * i + jj] + (i == jj ? cj - 2 * muq : 0);
      for (int k = 0; k < 3; k++) Bqv[3 + i][3 + k] = -0.5 * s.G[4 * k + i];
    }
    double Iw[3];
    ks_mat3_mulvec(Iw, I, w);
    for (int jj = 0; jj < 3; jj++) {
      double Ic[3] = {I[jj], I[3 + jj], I[6 + jj]}, ej[3] = {0, 0, 0}, t[3], u[3];
      ej[jj] = 1;
      cross3(t, w, Ic);  /* [ω]× I e_j */
      cross3(u, Iw, ej); /* [Iω]× e_j */
      for (int i = 0; i < 3; i++) Bvv[3 + i][3 + jj] = cj * I[3 * i + jj] + t[i] - u[i];
    }
    double pp[4], mp[4];
    for (int i = 0; i < 4; i++) {
      pp[i] = 2 * p[i];
      mp[i] = -2 * p[i];
    }
    add_column(A, val, rq, s.q0 + 3, 4, mp, 1, NULL); /* −2 p μ_quat */
    for (int i = 0; i < 4; i++) add_column(A, val, s.q0 + 3 + i, rq, 1, pp + i, 1, NULL); /* |p|² − 1 */
  }
  for (int c = 0; c < s.nq; c++) add_column(A, val, s.q0 + c, s.q0, s.nq, &Bqq[0][c], 7, NULL);
  for (int c = 0; c < s.nv; c++) {
    int64_t hint = -1;
    add_column(A, val, s.v0 + c, s.q0, s.nq, &Bqv[0][c], 6, &hint);
    add_column(A, val, s.v0 + c, s.v0, s.nv, &Bvv[0][c], 6, &hint);
  }
}

/* Every value of the Newton matrix, analytic. */
void ks_newton_matrix_fill_analytic(ks_newton_matrix *nm, ks_maximal *e, double t, double cj,
                                    const double *y, const double *yp, double *val) {
  const ks_model *m = e->m;
  memset(val, 0, sizeof(double) * (size_t)nm->A.nnz);
  ks_maximal_kinematics(e, y, y + e->off_v);
  ks_maximal_rows(e);
  double *tmu = nm->ftmp; /* (nv) Σ Jᵀμ in speed coordinates */
  memset(tmu, 0, sizeof(double) * (size_t)m->nv);
  for (int a = 0; a < m->nrow_active; a++) {
    if (!e->row_on[a]) continue;
    int j = m->row_joint[m->active_row[a]];
    double mu = y[e->off_mu + a];
    for (int side = 0; side < 2; side++) {
      int b = side ? m->joint_child[j] : m->joint_parent[j];
      if (b < 0) continue;
      int nb = m->body_particle[b] ? 3 : 6;
      for (int k = 0; k < nb; k++) tmu[m->body_vadr[b] + k] += e->rowJ[12 * a + 6 * side + k] * mu;
    }
  }
  for (int b = 0; b < m->nbody; b++) body_blocks(nm, e, y, tmu, b, cj, val);
  for (int j = 0; j < m->njoint; j++) joint_blocks(nm, e, y, j, val);
  for (int k = 0; k < m->nforce; k++) {
    if (m->force_type[k] == KS_FORCE_SPRING)
      spring_blocks(nm, e, y, k, val);
    else
      torque_blocks(nm, e, y, k, val);
  }
  (void)t;
  (void)yp;
}
