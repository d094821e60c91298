/* The IDA Newton matrix: pattern, colouring, coloured finite differences. */
#include "engine/maximal/newton_matrix.h"

#include "base/spatial.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Rows/columns of body b's kinematic (q) and dynamic (v) blocks. */
static void body_blocks(const ks_model *m, const ks_maximal *e, int b, int64_t *q0, int64_t *nq,
                        int64_t *v0, int64_t *nv) {
  *q0 = m->body_qadr[b];
  *nq = m->body_particle[b] ? 3 : 7;
  *v0 = e->off_v + m->body_vadr[b];
  *nv = m->body_particle[b] ? 3 : 6;
}

/* Rows of body a depend on the coordinates (and speeds if with_v) of body b. */
static int couple(ks_pattern_builder *pb, const ks_model *m, const ks_maximal *e, int a, int b,
                  int with_v) {
  if (a < 0 || b < 0) return 0;
  int64_t aq, anq, av, anv, bq, bnq, bv, bnv;
  body_blocks(m, e, a, &aq, &anq, &av, &anv);
  body_blocks(m, e, b, &bq, &bnq, &bv, &bnv);
  int rc = ks_pattern_add_block(pb, aq, anq, bq, bnq);
  if (!rc) rc = ks_pattern_add_block(pb, av, anv, bq, bnq);
  if (!rc && with_v) rc = ks_pattern_add_block(pb, aq, anq, bv, bnv);
  if (!rc && with_v) rc = ks_pattern_add_block(pb, av, anv, bv, bnv);
  return rc;
}

/* The structural pattern of the Newton matrix. */
static int build_pattern(ks_newton_matrix *nm, const ks_maximal *e) {
  const ks_model *m = e->m;
  ks_pattern_builder pb = {0};
  int rc = 0;
  for (int b = 0; b < m->nbody && !rc; b++) rc = couple(&pb, m, e, b, b, 1);
  for (int j = 0; j < m->njoint && !rc; j++) {
    rc = couple(&pb, m, e, m->joint_parent[j], m->joint_child[j], 0);
    if (!rc) rc = couple(&pb, m, e, m->joint_child[j], m->joint_parent[j], 0);
  }
  for (int k = 0; k < m->nforce && !rc; k++) {
    if (m->force_type[k] != KS_FORCE_SPRING) continue;
    rc = couple(&pb, m, e, m->force_body[2 * k], m->force_body[2 * k + 1], 1);
    if (!rc) rc = couple(&pb, m, e, m->force_body[2 * k + 1], m->force_body[2 * k], 1);
  }
  for (int a = 0; a < m->nrow_active && !rc; a++) {
    int j = m->row_joint[m->active_row[a]];
    int64_t lam = e->off_lam + a, mu = e->off_mu + a;
    for (int side = 0; side < 2 && !rc; side++) {
      int b = side ? m->joint_child[j] : m->joint_parent[j];
      if (b < 0) continue;
      int64_t q0, nq, v0, nv;
      body_blocks(m, e, b, &q0, &nq, &v0, &nv);
      rc = ks_pattern_add_block(&pb, v0, nv, lam, 1);     /* Jᵀλ */
      if (!rc) rc = ks_pattern_add_block(&pb, q0, nq, mu, 1); /* φ_qᵀμ */
      if (!rc) rc = ks_pattern_add_block(&pb, lam, 1, q0, nq); /* J v */
      if (!rc) rc = ks_pattern_add_block(&pb, lam, 1, v0, nv);
      if (!rc) rc = ks_pattern_add_block(&pb, mu, 1, q0, nq);  /* φ */
    }
    /* keep the diagonal in the pattern so KLU sees every column and row */
    if (!rc) rc = ks_pattern_add(&pb, lam, lam);
    if (!rc) rc = ks_pattern_add(&pb, mu, mu);
  }
  for (int b = 0; b < m->nbody && !rc; b++) {
    if (m->body_particle[b]) continue;
    int64_t row = e->off_mu + m->nrow_active + m->body_quatrow[b], p0 = m->body_qadr[b] + 3;
    rc = ks_pattern_add_block(&pb, row, 1, p0, 4);
    if (!rc) rc = ks_pattern_add_block(&pb, p0, 4, row, 1);
    if (!rc) rc = ks_pattern_add(&pb, row, row);
  }
  if (rc) {
    free(pb.pairs);
    return rc;
  }
  rc = ks_pattern_finish(&pb, e->ny, e->ny, &nm->A);
  if (!rc) rc = ks_csc_build_rows(&nm->A); /* for the colouring only */
  return rc;
}

/* Greedy distance-2 colouring of the first n columns (the coordinates and
 * speeds; multiplier columns are filled exactly): columns of one colour share no row. */
static int colour_columns(ks_newton_matrix *nm, int64_t n) {
  const ks_csc *A = &nm->A;
  int *colour = malloc(sizeof(int) * (size_t)(n + 1));
  int64_t *stamp = malloc(sizeof(int64_t) * (size_t)(n + 1));
  if (!colour || !stamp) {
    free(colour);
    free(stamp);
    return KS_ERR_MEMORY;
  }
  for (int64_t c = 0; c <= n; c++) stamp[c] = -1;
  int ncolour = 0;
  for (int64_t c = 0; c < n; c++) {
    for (int64_t k = A->colptr[c]; k < A->colptr[c + 1]; k++) {
      int64_t r = A->rowind[k];
      for (int64_t l = A->rowptr[r]; l < A->rowptr[r + 1]; l++) {
        int64_t c2 = A->colind[l];
        if (c2 < c && c2 < n) stamp[colour[c2]] = c;
      }
    }
    int k = 0;
    while (stamp[k] == c) k++;
    colour[c] = k;
    if (k + 1 > ncolour) ncolour = k + 1;
  }
  nm->ncolour = ncolour;
  nm->colour_adr = calloc((size_t)ncolour + 1, sizeof(int64_t));
  nm->colour_col = malloc(sizeof(int64_t) * (size_t)(n + 1));
  if (!nm->colour_adr || !nm->colour_col) {
    free(colour);
    free(stamp);
    return KS_ERR_MEMORY;
  }
  for (int64_t c = 0; c < n; c++) nm->colour_adr[colour[c] + 1]++;
  for (int k = 0; k < ncolour; k++) nm->colour_adr[k + 1] += nm->colour_adr[k];
  int64_t *fill = stamp;
  for (int k = 0; k < ncolour; k++) fill[k] = nm->colour_adr[k];
  for (int64_t c = 0; c < n; c++) nm->colour_col[fill[colour[c]]++] = c;
  free(colour);
  free(stamp);
  return 0;
}

/* Pattern, colouring and workspaces. */
int ks_newton_matrix_init(ks_newton_matrix *nm, const ks_maximal *e) {
  const ks_model *m = e->m;
  memset(nm, 0, sizeof *nm);
  int rc = build_pattern(nm, e);
  if (!rc) rc = colour_columns(nm, e->off_lam);
  /* the CSR view is not used after the colouring: nnz + ny indices less to hold */
  free(nm->A.rowptr);
  free(nm->A.colind);
  nm->A.rowptr = nm->A.colind = NULL;
  if (rc) return rc;
  size_t ny = (size_t)e->ny + 1;
  nm->ytmp = malloc(sizeof(double) * ny);
  nm->ftmp = malloc(sizeof(double) * ny);
  nm->yscale = malloc(sizeof(double) * ny);
  nm->pos_dyp = malloc(sizeof(int64_t) * ((size_t)m->nq + 12 * (size_t)m->nbody + 1));
  if (!nm->ytmp || !nm->ftmp || !nm->yscale || !nm->pos_dyp) return KS_ERR_MEMORY;
  for (int64_t i = 0; i < e->ny; i++) nm->yscale[i] = 1.0;
  for (int b = 0; b < m->nbody; b++)
    for (int i = 0; i < 3; i++) nm->yscale[m->body_qadr[b] + i] = m->length_scale;
  int64_t k = 0;
  for (int64_t i = 0; i < m->nq; i++) nm->pos_dyp[k++] = ks_csc_find(&nm->A, i, i);
  for (int b = 0; b < m->nbody; b++) {
    int64_t v0 = e->off_v + m->body_vadr[b];
    for (int i = 0; i < 3; i++) nm->pos_dyp[k++] = ks_csc_find(&nm->A, v0 + i, v0 + i);
    for (int i = 0; i < 9; i++)
      nm->pos_dyp[k++] = m->body_particle[b] ? -1 : ks_csc_find(&nm->A, v0 + 3 + i / 3, v0 + 3 + i % 3);
  }
  return 0;
}

/* Set the value at (row, col) of the pattern. */
static void put(const ks_newton_matrix *nm, double *val, int64_t row, int64_t col, double x) {
  int64_t p = ks_csc_find(&nm->A, row, col);
  if (p >= 0) val[p] = x;
}

/* The blocks that are linear in some unknown, written exactly over the
 * differences: J and φ_q of the constraint rows, the kinematic map K(q), and
 * the multiplier columns -Jᵀ and -φ_qᵀ. Differences of linear terms lose half
 * the digits (round-off / step), which stalls Newton at tight tolerances. */
static void exact_blocks(const ks_newton_matrix *nm, ks_maximal *e, const double *y, double *val) {
  const ks_model *m = e->m;
  ks_maximal_kinematics(e, y, y + e->off_v);
  ks_maximal_rows(e);
  for (int a = 0; a < m->nrow_active; a++) {
    int j = m->row_joint[m->active_row[a]];
    int64_t rl = e->off_lam + a, rm = e->off_mu + a;
    if (!e->row_on[a]) memset(e->rowJ + 12 * a, 0, 12 * sizeof(double)); /* a switched-off row */
    for (int side = 0; side < 2; side++) {
      int b = side ? m->joint_child[j] : m->joint_parent[j];
      if (b < 0) continue;
      const double *J = e->rowJ + 12 * a + 6 * side;
      int64_t q0 = m->body_qadr[b], v0 = e->off_v + m->body_vadr[b];
      int nb = m->body_particle[b] ? 3 : 6;
      for (int k = 0; k < nb; k++) {
        put(nm, val, rl, v0 + k, J[k]);  /* ∂(J v)/∂v */
        put(nm, val, v0 + k, rl, -J[k]); /* ∂(-Jᵀλ)/∂λ */
      }
      for (int k = 0; k < 3; k++) {
        put(nm, val, rm, q0 + k, J[k]);  /* ∂φ/∂r */
        put(nm, val, q0 + k, rm, -J[k]); /* ∂(-φ_rᵀμ)/∂μ */
      }
      if (m->body_particle[b]) continue;
      double G[12];
      ks_quat_gmat(G, y + q0 + 3);
      for (int i = 0; i < 4; i++) {
        double phip = 0;
        for (int k = 0; k < 3; k++) phip += 2 * J[3 + k] * G[4 * k + i];
        put(nm, val, rm, q0 + 3 + i, phip);  /* ∂φ/∂p = 2 J_ω G(p) */
        put(nm, val, q0 + 3 + i, rm, -phip); /* ∂(-φ_pᵀμ)/∂μ */
      }
    }
  }
  for (int a = 0; a < m->nrow_active; a++) {
    put(nm, val, e->off_lam + a, e->off_lam + a, e->row_on[a] ? 0.0 : 1.0);
    put(nm, val, e->off_mu + a, e->off_mu + a, e->row_on[a] ? 0.0 : 1.0);
  }
  for (int b = 0; b < m->nbody; b++) {
    int64_t q0 = m->body_qadr[b], v0 = e->off_v + m->body_vadr[b];
    for (int k = 0; k < 3; k++) put(nm, val, q0 + k, v0 + k, -1.0); /* ṙ - v */
    if (m->body_particle[b]) continue;
    const double *p = y + q0 + 3;
    double G[12];
    ks_quat_gmat(G, p);
    for (int i = 0; i < 4; i++)
      for (int k = 0; k < 3; k++) put(nm, val, q0 + 3 + i, v0 + 3 + k, -0.5 * G[4 * k + i]); /* ṗ - ½Gᵀω */
    int64_t rq = e->off_mu + m->nrow_active + m->body_quatrow[b];
    for (int i = 0; i < 4; i++) {
      put(nm, val, rq, q0 + 3 + i, 2 * p[i]);  /* |p|² - 1 */
      put(nm, val, q0 + 3 + i, rq, -2 * p[i]); /* -2 p μ */
    }
  }
}

/* Coloured finite differences plus cj ∂F/∂ẏ. */
void ks_newton_matrix_fill(ks_newton_matrix *nm, ks_maximal *e, double t, double cj, const double *y,
                           const double *yp, const double *F0, double *val) {
  const ks_model *m = e->m;
  const ks_csc *A = &nm->A;
  const double sqeps = 1.4901161193847656e-08;
  memcpy(nm->ytmp, y, sizeof(double) * (size_t)e->ny);
  for (int k = 0; k < nm->ncolour; k++) {
    for (int64_t l = nm->colour_adr[k]; l < nm->colour_adr[k + 1]; l++) {
      int64_t c = nm->colour_col[l];
      double h = sqeps * fmax(fabs(y[c]), nm->yscale[c]);
      nm->ytmp[c] = y[c] + h;
    }
    ks_maximal_residual(e, t, nm->ytmp, yp, nm->ftmp);
    for (int64_t l = nm->colour_adr[k]; l < nm->colour_adr[k + 1]; l++) {
      int64_t c = nm->colour_col[l];
      double h = nm->ytmp[c] - y[c];
      for (int64_t p = A->colptr[c]; p < A->colptr[c + 1]; p++)
        val[p] = (nm->ftmp[A->rowind[p]] - F0[A->rowind[p]]) / h;
      nm->ytmp[c] = y[c];
    }
  }
  exact_blocks(nm, e, y, val);
  int64_t k = 0;
  for (int64_t i = 0; i < m->nq; i++) val[nm->pos_dyp[k++]] += cj;
  for (int b = 0; b < m->nbody; b++) {
    for (int i = 0; i < 3; i++) val[nm->pos_dyp[k++]] += cj * m->body_mass[b];
    for (int i = 0; i < 9; i++, k++)
      if (nm->pos_dyp[k] >= 0) val[nm->pos_dyp[k]] += cj * m->body_inertia[9 * b + i];
  }
}

/* Free. */
void ks_newton_matrix_free(ks_newton_matrix *nm) {
  ks_csc_free(&nm->A);
  free(nm->colour_adr);
  free(nm->colour_col);
  free(nm->pos_dyp);
  free(nm->ytmp);
  free(nm->ftmp);
  free(nm->yscale);
  memset(nm, 0, sizeof *nm);
}
