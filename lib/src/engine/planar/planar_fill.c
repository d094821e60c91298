/* The planar residual and Newton fill on threads (planar_fill.h). */
#include "engine/planar/planar_fill.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "kanesim/status.h"

/* Where a pass's puts go: planning (A set; index NULL: only counted) or filling (dest set). */
typedef struct {
  const ks_csc *A;     /* planning: the pattern */
  int32_t *index;      /* planning: value index of each put, -1 outside the pattern */
  const int32_t *dest; /* filling: row_dest coding (planar_fill.h) */
  double *val, *slot;  /* filling: the values, the shared entries' slots */
  int64_t n;           /* puts so far */
} put_sink;

/* One put of x at (row, col): planned, or written where the plan says. */
static inline void sink_put(put_sink *s, int64_t row, int64_t col, double x) {
  if (s->A) {
    if (s->index) s->index[s->n] = (int32_t)ks_csc_find(s->A, row, col);
    s->n++;
    return;
  }
  int32_t d = s->dest[s->n++];
  if (d >= 0)
    s->val[d] = 0.0 + x; /* as val = 0, val += x did: -0 becomes +0 */
  else if (d <= -2)
    s->slot[-2 - d] = x;
}

/* The three puts of coordinate i: q̇ − v and M v̇ (mdiag: its mass entry). */
static void body_puts(put_sink *s, int64_t i, int64_t off_v, double cj, double mdiag) {
  sink_put(s, i, i, cj);
  sink_put(s, i, off_v + i, -1.0);
  sink_put(s, off_v + i, off_v + i, cj * mdiag);
}

/* The puts of active row a (r) in the order of the former loop over rows.
 * on = 0 (switched off: λ = μ = 0): ones on its two diagonal entries and
 * zeros for the rest, which change no sum (a sum started at +0 is never −0,
 * and s + 0 = s); g, H, v, lam, mu are not read then. */
static void row_puts(put_sink *s, const ks_planar_fill *pf, const ks_prow *r, int64_t a, int on,
                     const double g[6], const double H[36], const double *v, double lam, double mu) {
  int64_t ov = pf->off_v, ol = pf->off_lam + a, om = pf->off_mu + a;
  sink_put(s, ol, ol, on ? 0.0 : 1.0);
  sink_put(s, om, om, on ? 0.0 : 1.0);
  for (int z = 0; z < 6; z++) {
    if (!ks_prow_grad_mask(r, z)) continue;
    int64_t i = r->loc[z];
    double gz = on ? g[z] : 0.0, hv = 0;
    sink_put(s, ol, ov + i, gz);
    sink_put(s, om, i, gz);
    sink_put(s, i, om, on ? -gz : 0.0);
    sink_put(s, ov + i, ol, on ? -gz : 0.0);
    for (int zz = 0; zz < 6; zz++) {
      int64_t k = r->loc[zz];
      if (k < 0 || !ks_prow_hess_mask(r->kind, z, zz)) continue;
      double hq = 0, hl = 0;
      if (on) {
        hv += H[6 * zz + z] * v[k];
        hq = -mu * H[6 * z + zz];
        hl = -lam * H[6 * z + zz];
      }
      sink_put(s, i, k, hq);
      sink_put(s, ov + i, k, hl);
    }
    sink_put(s, ol, i, hv);
  }
}

/* Incidence lists of the coordinates: (row, location) pairs in row order. */
static int plan_incidences(ks_planar_fill *pf, const ks_pmodel *p) {
  int np = pf->np;
  pf->inc_ptr = calloc((size_t)np + 1, sizeof(int64_t));
  int64_t *next = malloc(sizeof(int64_t) * ((size_t)np + 1));
  if (!pf->inc_ptr || !next) {
    free(next);
    return KS_ERR_MEMORY;
  }
  for (int a = 0; a < pf->na; a++)
    for (int z = 0; z < 6; z++)
      if (p->rows[pf->act[a]].loc[z] >= 0) pf->inc_ptr[p->rows[pf->act[a]].loc[z] + 1]++;
  for (int i = 0; i < np; i++) pf->inc_ptr[i + 1] += pf->inc_ptr[i];
  memcpy(next, pf->inc_ptr, sizeof(int64_t) * (size_t)np);
  pf->inc_slot = malloc(sizeof(int64_t) * ((size_t)pf->inc_ptr[np] + 1));
  if (!pf->inc_slot) {
    free(next);
    return KS_ERR_MEMORY;
  }
  for (int a = 0; a < pf->na; a++)
    for (int z = 0; z < 6; z++) {
      int i = p->rows[pf->act[a]].loc[z];
      if (i >= 0) pf->inc_slot[next[i]++] = 6 * (int64_t)a + z;
    }
  free(next);
  return 0;
}

/* Value index of every put (body_dest, row_dest), then where each goes:
 * alone into its entry, or into a slot of a shared entry's sum. */
static int plan_puts(ks_planar_fill *pf, const ks_pmodel *p, const ks_csc *A) {
  int np = pf->np, na = pf->na;
  put_sink s = {A, NULL, NULL, NULL, NULL, 0};
  pf->row_first = malloc(sizeof(int64_t) * ((size_t)na + 1));
  pf->body_dest = malloc(sizeof(int32_t) * (3 * (size_t)np + 1));
  if (!pf->row_first || !pf->body_dest) return KS_ERR_MEMORY;
  for (int a = 0; a < na; a++) {
    pf->row_first[a] = s.n;
    row_puts(&s, pf, p->rows + pf->act[a], a, 0, NULL, NULL, NULL, 0, 0);
  }
  int64_t nput = pf->row_first[na] = s.n;
  if (A->nnz >= INT32_MAX || nput + 3 * (int64_t)np >= INT32_MAX - 2) return KS_ERR_MEMORY; /* 32-bit codes */
  pf->row_dest = malloc(sizeof(int32_t) * ((size_t)nput + 1));
  int64_t *count = calloc((size_t)A->nnz + 1, sizeof(int64_t));
  if (!pf->row_dest || !count) {
    free(count);
    return KS_ERR_MEMORY;
  }
  /* the searches, on the passes' threads (each put's place is known) */
#pragma omp parallel num_threads(pf->threads) if (pf->threads > 1)
  {
#pragma omp for schedule(static) nowait
    for (int i = 0; i < np; i++) {
      put_sink si = {A, pf->body_dest + 3 * (int64_t)i, NULL, NULL, NULL, 0};
      body_puts(&si, i, pf->off_v, 0, 0);
    }
#pragma omp for schedule(static)
    for (int a = 0; a < na; a++) {
      put_sink sr = {A, pf->row_dest + pf->row_first[a], NULL, NULL, NULL, 0};
      row_puts(&sr, pf, p->rows + pf->act[a], a, 0, NULL, NULL, NULL, 0, 0);
    }
  }
  for (int64_t k = 0; k < 3 * (int64_t)np; k++)
    if (pf->body_dest[k] >= 0) count[pf->body_dest[k]]++;
  for (int64_t k = 0; k < nput; k++)
    if (pf->row_dest[k] >= 0) count[pf->row_dest[k]]++;
  int64_t nslot = 0;
  for (int64_t k = 0; k < A->nnz; k++) {
    pf->nsum += count[k] != 1;
    if (count[k] > 1) nslot += count[k];
  }
  pf->sum_entry = malloc(sizeof(int32_t) * ((size_t)pf->nsum + 1));
  pf->sum_first = malloc(sizeof(int32_t) * ((size_t)pf->nsum + 1));
  pf->sum_slot = malloc(sizeof(int32_t) * ((size_t)nslot + 1));
  pf->slot = malloc(sizeof(double) * ((size_t)nslot + 1));
  if (!pf->sum_entry || !pf->sum_first || !pf->sum_slot || !pf->slot) {
    free(count);
    return KS_ERR_MEMORY;
  }
  /* count[k] becomes -1 (one put: written by it) or the next free place in sum_slot */
  int64_t e = 0, at = 0;
  for (int64_t k = 0; k < A->nnz; k++) {
    if (count[k] == 1) {
      count[k] = -1;
      continue;
    }
    pf->sum_entry[e] = (int32_t)k;
    pf->sum_first[e++] = (int32_t)at;
    int64_t c = count[k];
    count[k] = at;
    at += c;
  }
  pf->sum_first[e] = (int32_t)at;
  int64_t next_slot = 0; /* slots numbered in put order: body puts, then rows */
  for (int pass = 0; pass < 2; pass++) {
    int32_t *dest = pass ? pf->row_dest : pf->body_dest;
    int64_t n = pass ? nput : 3 * (int64_t)np;
    for (int64_t j = 0; j < n; j++) {
      int64_t k = dest[j];
      if (k < 0 || count[k] < 0) continue;
      pf->sum_slot[count[k]++] = (int32_t)next_slot;
      dest[j] = (int32_t)(-2 - next_slot++);
    }
  }
  free(count);
  return 0;
}

/* Plan the passes. */
int ks_planar_fill_init(ks_planar_fill *pf, const ks_pmodel *p, const int *act, int na, const ks_csc *A,
                        int threads) {
  memset(pf, 0, sizeof *pf);
  pf->threads = threads > 1 ? threads : 1;
  pf->np = p->np;
  pf->na = na;
  pf->act = act;
  pf->off_v = p->np;
  pf->off_lam = 2 * (int64_t)p->np;
  pf->off_mu = pf->off_lam + na;
  int rc = 0;
  if (pf->threads > 1) { /* the residual's two passes (one thread scatters directly) */
    pf->row_g = malloc(sizeof(double) * (6 * (size_t)na + 1));
    rc = !pf->row_g ? KS_ERR_MEMORY : plan_incidences(pf, p);
  }
  if (!rc) rc = plan_puts(pf, p, A);
  if (rc) ks_planar_fill_free(pf);
  return rc;
}

/* The residual on one thread: each row's terms scattered as it is evaluated
 * (the same operations in the same order per entry as the two passes; one
 * pass over memory instead of two). */
static void residual_serial(ks_planar_fill *pf, const ks_pmodel *p, const int *on, const double *f,
                            const double *y, const double *yp, double *F) {
  const double *q = y, *v = y + pf->off_v, *lam = y + pf->off_lam, *mu = y + pf->off_mu;
  double *Fq = F, *Fv = F + pf->off_v, *Fl = F + pf->off_lam, *Fm = F + pf->off_mu;
  for (int i = 0; i < pf->np; i++) {
    Fq[i] = yp[i] - v[i];
    Fv[i] = p->mdiag[i] * yp[pf->off_v + i] - f[i];
  }
  for (int a = 0; a < pf->na; a++) {
    if (!on[a]) { /* switched off: λ = μ = 0 */
      Fl[a] = lam[a];
      Fm[a] = mu[a];
      continue;
    }
    const ks_prow *r = p->rows + pf->act[a];
    double phi, g[6], jv = 0;
    ks_prow_eval(r, q, &phi, g, NULL);
    for (int z = 0; z < 6; z++) {
      int i = r->loc[z];
      if (i < 0) continue;
      jv += g[z] * v[i];
      Fq[i] -= g[z] * mu[a];
      Fv[i] -= g[z] * lam[a];
    }
    Fl[a] = jv;
    Fm[a] = phi;
  }
}

/* The residual: rows, then coordinates gathering their rows' terms (one thread: residual_serial). */
void ks_planar_fill_residual(ks_planar_fill *pf, const ks_pmodel *p, const int *on, const double *f,
                             const double *y, const double *yp, double *F) {
  if (pf->threads <= 1) {
    residual_serial(pf, p, on, f, y, yp, F);
    return;
  }
  int np = pf->np, na = pf->na;
  const double *q = y, *v = y + pf->off_v, *lam = y + pf->off_lam, *mu = y + pf->off_mu;
  double *Fq = F, *Fv = F + pf->off_v, *Fl = F + pf->off_lam, *Fm = F + pf->off_mu;
#pragma omp parallel num_threads(pf->threads)
  {
#pragma omp for schedule(static)
    for (int a = 0; a < na; a++) {
      if (!on[a]) { /* switched off: λ = μ = 0 */
        Fl[a] = lam[a];
        Fm[a] = mu[a];
        continue;
      }
      const ks_prow *r = p->rows + pf->act[a];
      double phi, *g = pf->row_g + 6 * (int64_t)a, jv = 0;
      ks_prow_eval(r, q, &phi, g, NULL);
      for (int z = 0; z < 6; z++)
        if (r->loc[z] >= 0) jv += g[z] * v[r->loc[z]];
      Fl[a] = jv;
      Fm[a] = phi;
    }
#pragma omp for schedule(static)
    for (int i = 0; i < np; i++) {
      double fq = yp[i] - v[i], fv = p->mdiag[i] * yp[pf->off_v + i] - f[i];
      for (int64_t j = pf->inc_ptr[i]; j < pf->inc_ptr[i + 1]; j++) {
        int64_t slot = pf->inc_slot[j], a = slot / 6;
        if (!on[a]) continue;
        fq -= pf->row_g[slot] * mu[a];
        fv -= pf->row_g[slot] * lam[a];
      }
      Fq[i] = fq;
      Fv[i] = fv;
    }
  }
}

/* The Newton matrix but the force elements: coordinates' and rows' puts, then the shared entries' sums. */
void ks_planar_fill_newton(ks_planar_fill *pf, const ks_pmodel *p, const int *on, double cj, const double *y,
                           double *val) {
  int np = pf->np, na = pf->na;
  const double *q = y, *v = y + pf->off_v, *lam = y + pf->off_lam, *mu = y + pf->off_mu;
#pragma omp parallel num_threads(pf->threads) if (pf->threads > 1)
  {
#pragma omp for schedule(static) nowait
    for (int i = 0; i < np; i++) {
      put_sink s = {NULL, NULL, pf->body_dest + 3 * (int64_t)i, val, pf->slot, 0};
      body_puts(&s, i, pf->off_v, cj, p->mdiag[i]);
    }
#pragma omp for schedule(static)
    for (int a = 0; a < na; a++) {
      const ks_prow *r = p->rows + pf->act[a];
      double phi, g[6], H[36];
      if (on[a]) ks_prow_eval(r, q, &phi, g, H);
      put_sink s = {NULL, NULL, pf->row_dest + pf->row_first[a], val, pf->slot, 0};
      row_puts(&s, pf, r, a, on[a], g, H, v, lam[a], mu[a]);
    }
#pragma omp for schedule(static)
    for (int64_t e = 0; e < pf->nsum; e++) {
      double sum = 0;
      for (int64_t j = pf->sum_first[e]; j < pf->sum_first[e + 1]; j++) sum += pf->slot[pf->sum_slot[j]];
      val[pf->sum_entry[e]] = sum;
    }
  }
}

/* Free the plan. */
void ks_planar_fill_free(ks_planar_fill *pf) {
  free(pf->row_g);
  free(pf->inc_ptr);
  free(pf->inc_slot);
  free(pf->body_dest);
  free(pf->row_first);
  free(pf->row_dest);
  free(pf->slot);
  free(pf->sum_entry);
  free(pf->sum_first);
  free(pf->sum_slot);
  memset(pf, 0, sizeof *pf);
}
