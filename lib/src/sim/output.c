/* Output rows: the only place that makes them. Each engine gives the output
 * quantities at the current state as a frame through the engine interface
 * (engine.h, model/output_frame.h: joint coordinates, rates and
 * accelerations, body positions, joint loads; the maximal paths from the
 * acceleration-level system, never from the BDF algebraic variables), and the
 * row's columns are made from it here, in the order of the column names made
 * here too. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim/sim_internal.h"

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
    if (s->opt.poses) {
      rc |= add_col(s, &n, nm, ".qw", 0);
      rc |= add_col(s, &n, nm, ".qx", 0);
      rc |= add_col(s, &n, nm, ".qy", 0);
      rc |= add_col(s, &n, nm, ".qz", 0);
    }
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
  if (s->opt.energy) {
    rc |= add_col(s, &n, "T", "", 0);
    rc |= add_col(s, &n, "V", "", 0);
  }
  *count = n;
  return rc;
}

/* Build the output column names and the frame. */
int ks_sim_columns_init(ks_sim *s) {
  int n = 0;
  columns(s, &n);
  s->colname = calloc((size_t)n, sizeof(char *));
  if (!s->colname) return KS_ERR_MEMORY;
  s->ncol = n;
  if (columns(s, &n)) return KS_ERR_MEMORY;
  s->cols = (ks_output_columns){s->opt.reactions, s->opt.poses, s->opt.energy};
  return ks_output_frame_init(&s->frame, s->m, &s->cols);
}

/* Number of output columns. */
int ks_sim_ncolumns(const ks_sim *s) { return s->ncol; }

/* Name of column i. */
const char *ks_sim_column_name(const ks_sim *s, int i) {
  return i >= 0 && i < s->ncol ? s->colname[i] : "";
}

/* The index of column name, -1 if absent (or name is NULL). */
int ks_sim_column_index(const ks_sim *s, const char *name) {
  if (!name) return -1;
  for (int i = 0; i < s->ncol; i++)
    if (!strcmp(s->colname[i], name)) return i;
  return -1;
}

/* The row's columns from a frame: t; each joint with coordinates its q.., u..,
 * a..; each body's x, y, z (with poses qw qx qy qz); with loads each joint's
 * Fx Fy Fz Mx My Mz; with energy T, V (the order of the column names above). */
void ks_output_frame_row(const ks_model *m, const ks_output_columns *cols, const ks_output_frame *f, double *row) {
  int c = 0;
  row[c++] = f->t;
  for (int j = 0; j < m->njoint; j++) {
    int nq = m->joint_nq[j], nu = m->joint_nu[j];
    if (nq == 0) continue;
    for (int k = 0; k < nq; k++) row[c++] = f->joint_q[7 * j + k];
    for (int k = 0; k < nu; k++) row[c++] = f->joint_u[6 * j + k];
    for (int k = 0; k < nu; k++) row[c++] = f->joint_a[6 * j + k];
  }
  for (int b = 0; b < m->nbody; b++) {
    for (int k = 0; k < 3; k++) row[c++] = f->body_x[3 * b + k];
    if (cols->poses)
      for (int k = 0; k < 4; k++) row[c++] = f->body_q[4 * b + k];
  }
  if (cols->loads)
    for (int k = 0; k < 6 * m->njoint; k++) row[c++] = f->load[k];
  if (cols->energy) {
    row[c++] = f->energy[0];
    row[c++] = f->energy[1];
  }
}

/* The facade's part of a frame: orientations from the maximal state, energies. */
static void frame_extras(ks_sim *s, ks_output_frame *f) {
  if (f->body_q)
    for (int b = 0; b < s->m->nbody; b++) {
      double x[3];
      ks_sim_body_pose(s, b, x, f->body_q + 4 * b);
    }
  if (s->cols.energy) ks_sim_energy(s, &f->energy[0], &f->energy[1]);
}

/* The engine's frame at the current state. */
static int current_frame(ks_sim *s, ks_error *err) {
  return s->engine.ops->frame(s->engine.data, s->t, s->yout, &s->frame, err);
}

/* The output row into a buffer of n values. */
int ks_sim_output_row_n(ks_sim *s, double *row, int n, ks_error *err) {
  if (n < s->ncol)
    return ks_error_set(err, KS_ERR_ARGUMENT, "%s: the output row has %d columns, the buffer %d",
                        s->m->scene->source, s->ncol, n);
  return ks_sim_output_row(s, row, err);
}

/* A joint's load from the frame at the current state. */
int ks_sim_joint_load(ks_sim *s, int j, double F[3], double M[3], ks_error *err) {
  if (!s->opt.reactions)
    return ks_error_set(err, KS_ERR_ARGUMENT, "%s: joint loads need the reactions option", s->m->scene->source);
  if (j < 0 || j >= s->m->njoint)
    return ks_error_set(err, KS_ERR_ARGUMENT, "%s: no joint %d (the scene has %d)", s->m->scene->source, j,
                        s->m->njoint);
  int rc = current_frame(s, err);
  if (rc) return rc;
  memcpy(F, s->frame.load + 6 * j, 3 * sizeof(double));
  memcpy(M, s->frame.load + 6 * j + 3, 3 * sizeof(double));
  return 0;
}

/* The output row at the current state, from the engine's frame there. */
int ks_sim_output_row(ks_sim *s, double *row, ks_error *err) {
  ks_output_frame *f = &s->frame;
  int rc = s->engine.ops->frame(s->engine.data, s->t, s->yout, f, err);
  if (rc) return rc;
  frame_extras(s, f);
  ks_output_frame_row(s->m, &s->cols, f, row);
  return 0;
}
