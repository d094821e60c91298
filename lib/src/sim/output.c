/* Output rows: the only place that makes them. Each engine gives the output
 * quantities at the current state as a frame (model/output_frame.h: joint
 * coordinates, rates and accelerations, body positions, joint loads; the
 * maximal paths from the acceleration-level system, never from the BDF
 * algebraic variables), and the row's columns are made from it here, in the
 * order of the column names made here too. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "linalg/block_columns.h"
#include "model/joint_load.h"
#include "model/joint_rows.h"
#include "kanesim/putd.h"
#include "model/kinematics.h"
#include "sim/sim_internal.h"
#include "base/spatial.h"

/* Append the column name NAME + suffix (+ k when k > 0). */
static int add_col(ks_sim *s, int *n, const char *name, const char *suffix, int k) {
  char buf[512];
  if (k > 0)
    snprintf(buf, sizeof buf, "%s%s%d", name, suffix, k);
  else
    snprintf(buf, sizeof buf, "%s%s", name, suffix);
  if (s->colname) {
    s->colname[*n] = malloc(strlen(buf) + 1);
    if (!s->colname[*n]) return KS_ERR_MEMORY;
    strcpy(s->colname[*n], buf);
  }
  (*n)++;
  return 0;
}

/* Count (names NULL) or write the column names. */
static int columns(ks_sim *s, int *count) {
  const ks_model *m = s->m;
  const ks_scene *sc = m->scene;
  int n = 0, rc = 0;
  rc |= add_col(s, &n, "t", "", 0);
  for (int j = 0; j < m->njoint; j++) {
    const char *nm = sc->joints[j].name;
    int nq = m->joint_nq[j], nu = m->joint_nu[j];
    if (nq == 0) continue;
    if (nq == 1) {
      rc |= add_col(s, &n, nm, ".q", 0);
      rc |= add_col(s, &n, nm, ".u", 0);
      rc |= add_col(s, &n, nm, ".a", 0);
    } else {
      for (int k = 1; k <= nq; k++) rc |= add_col(s, &n, nm, ".q", k);
      for (int k = 1; k <= nu; k++) rc |= add_col(s, &n, nm, ".u", k);
      for (int k = 1; k <= nu; k++) rc |= add_col(s, &n, nm, ".a", k);
    }
  }
  for (int b = 0; b < m->nbody; b++) {
    const char *nm = sc->bodies[b].name;
    rc |= add_col(s, &n, nm, ".x", 0);
    rc |= add_col(s, &n, nm, ".y", 0);
    rc |= add_col(s, &n, nm, ".z", 0);
  }
  if (s->opt.reactions) {
    static const char *lc[6] = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};
    for (int j = 0; j < m->njoint; j++)
      for (int k = 0; k < 6; k++) {
        char f[8];
        snprintf(f, sizeof f, ".%s", lc[k]);
        rc |= add_col(s, &n, sc->joints[j].name, f, 0);
      }
  }
  *count = n;
  return rc;
}

/* Build the output column names and the output workspaces. */
int ks_sim_columns_init(ks_sim *s) {
  const ks_model *m = s->m;
  int n = 0;
  columns(s, &n);
  s->colname = calloc((size_t)n, sizeof(char *));
  if (!s->colname) return KS_ERR_MEMORY;
  s->ncol = n;
  if (columns(s, &n)) return KS_ERR_MEMORY;
  s->qprev = malloc(sizeof(double) * 7 * ((size_t)m->njoint + 1));
  s->vdot = malloc(sizeof(double) * ((size_t)m->nv + 1));
  s->lambda = malloc(sizeof(double) * ((size_t)m->nrow_active + 1));
  s->lam_full = malloc(sizeof(double) * ((size_t)m->nrow + 1));
  if (!s->qprev || !s->vdot || !s->lambda || !s->lam_full) return KS_ERR_MEMORY;
  for (int j = 0; j < m->njoint; j++) memcpy(s->qprev + 7 * j, m->scene->joints[j].q0, 7 * sizeof(double));
  return ks_output_frame_init(&s->frame, m, s->opt.reactions);
}

/* Number of output columns. */
int ks_sim_ncolumns(const ks_sim *s) { return s->ncol; }

/* Name of column i. */
const char *ks_sim_column_name(const ks_sim *s, int i) {
  return i >= 0 && i < s->ncol ? s->colname[i] : "";
}

/* Minimum-norm multipliers of the loop blocks that have dependent rows:
 * among all λ over the block's rows giving the same generalised constraint
 * forces, the one of least norm (moments divided by the length scale). */
static int minnorm_blocks(ks_sim *s) {
  const ks_model *m = s->m;
  ks_maximal *e = &s->eng;
  int rc = 0;
  for (int k = 0; k < m->nblock && !rc; k++) {
    int r0 = m->block_rowadr[k], nr = m->block_rowadr[k + 1] - r0;
    if (m->block_rank[k] == nr) continue;
    /* a block too large for the dense kernel keeps the loads of its dependent
     * rows at zero (determinate components are unaffected; issue #4 note) */
    if ((double)nr * 6.0 * nr > 4e6) continue;
    int *col = malloc(sizeof(int) * ((size_t)m->nbody + 1));
    if (!col) return KS_ERR_MEMORY;
    for (int b = 0; b < m->nbody; b++) col[b] = -1;
    int n = ks_block_columns(m, m->block_rows + r0, nr, col);
    double *A = calloc((size_t)n * nr + 1, sizeof(double));
    double *rhs = calloc((size_t)n + 1, sizeof(double));
    double *lam = calloc((size_t)nr + 1, sizeof(double));
    size_t nw = ks_putd_workspace(n, nr), nmw = ks_putd_minnorm_workspace(n, nr);
    double *work = malloc(sizeof(double) * (nw + 1));
    double *mwork = malloc(sizeof(double) * (nmw + 1));
    int *iwork = malloc(sizeof(int) * (ks_putd_iworkspace(n, nr) + 1));
    if (!A || !rhs || !lam || !work || !mwork || !iwork) {
      rc = KS_ERR_MEMORY;
    } else {
      for (int i = 0; i < nr; i++) {
        int r = m->block_rows[r0 + i], j = m->row_joint[r];
        double phi, J[12];
        ks_row_eval(m, r, e->xpos, e->xmat, &phi, J, J + 6);
        double w = m->row_kind[r] == KS_ROW_ANGULAR ? m->length_scale : 1.0;
        for (int t = 0; t < 2; t++) {
          int b = t ? m->joint_child[j] : m->joint_parent[j];
          if (b < 0) continue;
          int nb = m->body_particle[b] ? 3 : 6;
          for (int c = 0; c < nb; c++) {
            A[(size_t)i * n + col[b] + c] += J[6 * t + c] * w;
            rhs[col[b] + c] += J[6 * t + c] * s->lam_full[r];
          }
        }
      }
      ks_putd f;
      ks_putd_options opt = {KS_PUTD_STABLE, KS_PUTD_PIVOT_NORM, 1e-10};
      if (ks_putd_factor(&f, n, nr, A, n, &opt, work, iwork) == 0) {
        ks_putd_minnorm_multipliers(&f, lam, rhs, mwork);
        for (int i = 0; i < nr; i++) {
          int r = m->block_rows[r0 + i];
          double w = m->row_kind[r] == KS_ROW_ANGULAR ? m->length_scale : 1.0;
          s->lam_full[r] = lam[i] * w;
        }
      }
    }
    free(A); free(rhs); free(lam); free(work); free(mwork); free(iwork); free(col);
  }
  return rc;
}

/* Load that joint j's rows exert on the child (F world; M world about the child frame origin). */
static void joint_load(ks_sim *s, int j, double F[3], double M[3]) {
  const ks_model *m = s->m;
  ks_maximal *e = &s->eng;
  int a = m->joint_parent[j], b = m->joint_child[j];
  int side = b >= 0 ? 1 : 0, body = side ? b : a;
  double f[3] = {0, 0, 0}, mb[3] = {0, 0, 0};
  for (int k = 0; k < m->joint_nrow[j]; k++) {
    int r = m->joint_rowadr[j] + k;
    double phi, J[12];
    ks_row_eval(m, r, e->xpos, e->xmat, &phi, J, J + 6);
    const double *Js = J + 6 * side;
    for (int i = 0; i < 3; i++) {
      f[i] += Js[i] * s->lam_full[r];
      mb[i] += Js[3 + i] * s->lam_full[r];
    }
  }
  double mw[3];
  if (body < 0 || m->body_particle[body]) {
    mw[0] = mw[1] = mw[2] = 0;
  } else {
    ks_mat3_mulvec(mw, e->xmat + 9 * body, mb);
  }
  ks_joint_load_at_child(m, j, e->xpos, e->xmat, f, mw, F, M);
}

/* Each joint's force and moment (6 columns a joint) from s->lambda, with the
 * minimum-norm split over the dependent rows of small loop blocks. */
static int fill_loads(ks_sim *s, double *out) {
  const ks_model *m = s->m;
  for (int r = 0; r < m->nrow; r++) s->lam_full[r] = m->row_active[r] >= 0 ? s->lambda[m->row_active[r]] : 0.0;
  int rc = minnorm_blocks(s);
  if (rc) return rc;
  int c = 0;
  for (int j = 0; j < m->njoint; j++) {
    double F[3], M[3];
    joint_load(s, j, F, M);
    for (int k = 0; k < 3; k++) out[c++] = F[k];
    for (int k = 0; k < 3; k++) out[c++] = M[k];
  }
  return 0;
}

/* The row's columns from a frame: t; each joint with coordinates its q.., u..,
 * a..; each body's x, y, z; with reactions each joint's Fx Fy Fz Mx My Mz
 * (the order of the column names above). */
void ks_output_frame_row(const ks_model *m, int reactions, const ks_output_frame *f, double *row) {
  int c = 0;
  row[c++] = f->t;
  for (int j = 0; j < m->njoint; j++) {
    int nq = m->joint_nq[j], nu = m->joint_nu[j];
    if (nq == 0) continue;
    for (int k = 0; k < nq; k++) row[c++] = f->joint_q[7 * j + k];
    for (int k = 0; k < nu; k++) row[c++] = f->joint_u[6 * j + k];
    for (int k = 0; k < nu; k++) row[c++] = f->joint_a[6 * j + k];
  }
  for (int b = 0; b < m->nbody; b++)
    for (int k = 0; k < 3; k++) row[c++] = f->body_x[3 * b + k];
  if (reactions)
    for (int k = 0; k < 6 * m->njoint; k++) row[c++] = f->load[k];
}

/* The joint and body quantities of a frame from the maximal state (q, v) with
 * the accelerations in s->vdot; joint angles continue from the last row's. */
static void frame_from_maximal(ks_sim *s, const double *q, const double *v, ks_output_frame *f) {
  const ks_model *m = s->m;
  f->t = s->t;
  for (int j = 0; j < m->njoint; j++) {
    int nq = m->joint_nq[j];
    if (nq == 0) continue;
    ks_joint_state(m, j, q, v, s->qprev + 7 * j, f->joint_q + 7 * j, NULL);
    ks_joint_rates_accels(m, j, q, v, s->vdot, f->joint_u + 6 * j, f->joint_a + 6 * j);
    memcpy(s->qprev + 7 * j, f->joint_q + 7 * j, sizeof(double) * (size_t)nq);
  }
  for (int b = 0; b < m->nbody; b++) memcpy(f->body_x + 3 * b, q + m->body_qadr[b], 3 * sizeof(double));
}

/* The frame of the joint-coordinate path. Where the scene has dependent rows
 * its loads are statically indeterminate: the engine's recursion puts them all
 * on the rows it keeps, so the loads are recomputed here from the
 * acceleration-level system at the same state, with the minimum-norm split the
 * contract asks for (the determinate parts agree to 1e-12,
 * tests/test_joint_loops.c; stress.redundant_door_joint). */
static int joint_path_frame(ks_sim *s, ks_output_frame *f, ks_error *err) {
  const ks_model *m = s->m;
  int rc = ks_joint_engine_output_frame(s->je, f, err);
  if (rc || !s->opt.reactions || m->nrow_active == m->nrow) return rc;
  if (ks_maximal_accelerations(&s->eng, s->t, ks_sim_q(s), ks_sim_v(s), s->vdot, s->lambda))
    return 0; /* singular at this instant: the engine's own loads stay */
  rc = fill_loads(s, f->load);
  return rc ? ks_error_set(err, rc, "out of memory computing joint loads") : 0;
}

/* The error of a singular acceleration-level system at the current time. */
static int singular_error(ks_sim *s, ks_error *err) {
  return ks_error_set(err, KS_ERR_SINGULAR,
                      "%s: singular acceleration system at t = %.9g (a configuration where the "
                      "constraints lose rank)", s->m->scene->source, s->t);
}

/* The frame of the maximal path from the 3-D acceleration-level system (its
 * KKT factorisation is built on the first call). */
static int maximal_frame(ks_sim *s, ks_output_frame *f, ks_error *err) {
  const double *q = ks_sim_q(s), *v = ks_sim_v(s);
  if (ks_maximal_accelerations(&s->eng, s->t, q, v, s->vdot, s->lambda)) return singular_error(s, err);
  frame_from_maximal(s, q, v, f);
  if (s->opt.reactions) {
    int rc = fill_loads(s, f->load);
    if (rc) return ks_error_set(err, rc, "out of memory computing joint loads");
  }
  return 0;
}

/* The frame of planar mode: accelerations from the planar engine's own
 * acceleration-level system, and joint loads from its in-plane multipliers
 * when the scene is flat (planar_loads.h), so that the 3-D system is never
 * built; a scene that is not flat takes its loads (and with them its
 * accelerations) from the 3-D system, as before. */
static int planar_frame(ks_sim *s, ks_output_frame *f, ks_error *err) {
  if (s->opt.reactions && !ks_planar_engine_loads_in_plane(s->pe)) return maximal_frame(s, f, err);
  const double *q = ks_sim_q(s), *v = ks_sim_v(s);
  if (ks_planar_engine_output(s->pe, q, &s->eng, s->vdot, s->opt.reactions ? f->load : NULL))
    return singular_error(s, err);
  frame_from_maximal(s, q, v, f);
  return 0;
}

/* The output row at the current state. */
int ks_sim_output_row(ks_sim *s, double *row, ks_error *err) {
  ks_output_frame *f = &s->frame;
  int rc = s->je ? joint_path_frame(s, f, err) : s->pe ? planar_frame(s, f, err) : maximal_frame(s, f, err);
  if (!rc) ks_output_frame_row(s->m, s->opt.reactions, f, row);
  return rc;
}
