/* KLU orderings (lib/src/ordering.c): names and the fields set; the
 * user-ordering callbacks give permutations in KLU's sense (on a grid: the
 * fill KLU gets with METIS' permutation is the callback's count and far below
 * that of its inverse); on the Newton-matrix patterns of chains, of two
 * separate chains (several BTF blocks) and of the rhombic linkage, every
 * ordering, with KLU's BTF on and off, analyses, factors, refactors and solves
 * a diagonally dominant matrix with random values in the pattern to the same
 * solution, and does so through SUNDIALS' KLU solver too. Prints the fill.
 *
 * The KLU linear solver (lib/src/klu_solver.c) keeps a refactorisation whose
 * pivot ratio is tiny only because of the matrix's scaling, and replaces one
 * whose stale pivot sequence meets a tiny pivot (case refactor).
 *
 *   test_ordering parse|grid|chain|rhombic|refactor [SCENE_DIR] */
#include "testutil.h"

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "solver/klu_solver.h"
#include "model/maximal.h"
#include "engine/maximal/newton_matrix.h"
#include "solver/ordering.h"
#include "testrand.h"

/* 1 when p (n) holds each of 0..n-1 once. */
static int is_perm(int64_t n, const int64_t *p) {
  char *seen = calloc((size_t)n + 1, 1);
  int ok = seen != NULL;
  for (int64_t k = 0; k < n && ok; k++) {
    if (p[k] < 0 || p[k] >= n || seen[p[k]]) ok = 0;
    else seen[p[k]] = 1;
  }
  free(seen);
  return ok;
}

/* Entries of L + U (+ the off-diagonal blocks of the BTF form), the unit
 * diagonal of L not counted. */
static int64_t lu_nnz(const klu_l_numeric *num, int64_t n) { return num->lnz + num->unz - n + num->nzoff; }

/* Names, resolution and the fields each ordering sets. */
static void test_parse(void) {
  static const char *names[] = {"auto", "metis", "amd", "colamd", "natural"};
  for (int k = 0; k < 5; k++) {
    CHECK(ks_ordering_parse(names[k]) == k, "parse %s", names[k]);
    CHECK(!strcmp(ks_ordering_name(k), names[k]), "name %d", k);
  }
  CHECK(ks_ordering_parse("METIS") == -1 && ks_ordering_parse("") == -1 && ks_ordering_parse(NULL) == -1 &&
            ks_ordering_parse("amd ") == -1,
        "bad names");
  CHECK(!strcmp(ks_ordering_name(-1), "?") && !strcmp(ks_ordering_name(5), "?"), "bad enum");
  int a = ks_ordering_resolve(KS_ORDER_AUTO);
  CHECK(a >= KS_ORDER_METIS && a <= KS_ORDER_NATURAL, "auto resolves to %d", a);
  for (int k = 1; k < 5; k++) CHECK(ks_ordering_resolve(k) == k, "resolve %d", k);

  klu_l_common c;
  klu_l_defaults(&c);
  CHECK(!ks_ordering_apply_klu(&c, KS_ORDER_METIS) && c.ordering == 3 && c.user_order == ks_ordering_metis_klu,
        "apply metis");
  CHECK(!ks_ordering_apply_klu(&c, KS_ORDER_AMD) && c.ordering == 0 && !c.user_order, "apply amd");
  CHECK(!ks_ordering_apply_klu(&c, KS_ORDER_COLAMD) && c.ordering == 1 && !c.user_order, "apply colamd");
  CHECK(c.btf == 1 && c.user_data == NULL, "btf and user_data left as klu_l_defaults sets them");
  CHECK(!ks_ordering_apply_klu(&c, KS_ORDER_NATURAL) && c.ordering == 3 && c.user_order == ks_ordering_given_klu &&
            c.user_data == NULL && c.btf == 0,
        "apply natural (pattern: the matrix's own order)");
  int64_t p3[3] = {2, 0, 1};
  ks_matrix_order given = {3, p3}, none = {3, NULL};
  for (int o = KS_ORDER_METIS; o <= KS_ORDER_NATURAL; o++) {
    klu_l_defaults(&c);
    CHECK(!ks_ordering_apply_klu_given(&c, o, &given) && c.ordering == 3 && c.user_order == ks_ordering_given_klu &&
              c.user_data == &given && c.btf == 0,
          "apply %s with a given order", ks_ordering_name(o));
  }
  klu_l_defaults(&c);
  CHECK(!ks_ordering_apply_klu_given(&c, KS_ORDER_COLAMD, &none) && c.ordering == 1 && c.btf == 1,
        "apply colamd with no given order");
  CHECK(!ks_ordering_apply_klu(&c, KS_ORDER_AUTO), "apply auto");
  CHECK(ks_ordering_apply_klu(&c, -1) == KS_ERR_ARGUMENT && ks_ordering_apply_klu(&c, 5) == KS_ERR_ARGUMENT &&
            ks_ordering_apply_klu(NULL, KS_ORDER_AMD) == KS_ERR_ARGUMENT,
        "apply bad");
  ks_ordering_choice ch = {KS_ORDER_COLAMD, NULL};
  klu_l_defaults(&c);
  ks_ordering_configure_klu(&c, &ch);
  CHECK(c.ordering == 1, "configure hook");
  ch.ordering = KS_ORDER_METIS;
  ch.order = &given;
  ks_ordering_configure_klu(&c, &ch);
  CHECK(c.ordering == 3 && c.user_data == &given, "configure hook, given order");
  /* the given-order callback: the order when sizes match, else the identity */
  int64_t ap[4] = {0, 1, 2, 3}, ai[3] = {0, 1, 2}, q[3];
  c.user_data = &given;
  CHECK(ks_ordering_given_klu(3, ap, ai, q, &c) == 3 && q[0] == 2 && q[1] == 0 && q[2] == 1, "given order");
  given.n = 4;
  CHECK(ks_ordering_given_klu(3, ap, ai, q, &c) == 3 && q[0] == 0 && q[2] == 2, "size mismatch: identity");
  CHECK(ks_ordering_apply_sunklu(NULL, KS_ORDER_AMD) == KS_ERR_ARGUMENT, "sunklu NULL");

  /* METIS' idx_t is 32-bit: a bigger matrix is refused before any array is read */
  int64_t dummy[2] = {0, 0};
  CHECK(ks_ordering_metis((int64_t)INT32_MAX + 5, dummy, dummy, dummy, NULL) == KS_ERR_ARGUMENT, "n > idx_t");
  CHECK(ks_ordering_metis_klu((SuiteSparse_long)INT32_MAX + 5, dummy, dummy, dummy, &c) == 0,
        "callback fails (0) when n > idx_t");
  int64_t bp[3] = {0, 2, 3}, bi[3] = {0, 5, 1}, perm[2];
  CHECK(ks_ordering_metis(2, bp, bi, perm, NULL) == KS_ERR_ARGUMENT, "row index out of range");
  /* no off-diagonal entry: METIS is not called, identity */
  int64_t dp[4] = {0, 1, 2, 3}, di[3] = {0, 1, 2}, dperm[3];
  double lnz = 0;
  CHECK(!ks_ordering_metis(3, dp, di, dperm, &lnz) && dperm[0] == 0 && dperm[2] == 2 && lnz == 3,
        "diagonal matrix");
}

/* The 5-point Laplacian pattern of an m x m grid. */
static int grid_pattern(int m, ks_csc *A) {
  ks_pattern_builder pb = {0};
  int rc = 0;
  for (int i = 0; i < m && !rc; i++)
    for (int j = 0; j < m && !rc; j++) {
      int64_t k = (int64_t)i * m + j;
      rc = ks_pattern_add(&pb, k, k);
      if (!rc && i > 0) rc = ks_pattern_add(&pb, k - m, k);
      if (!rc && i < m - 1) rc = ks_pattern_add(&pb, k + m, k);
      if (!rc && j > 0) rc = ks_pattern_add(&pb, k - 1, k);
      if (!rc && j < m - 1) rc = ks_pattern_add(&pb, k + 1, k);
    }
  if (rc) {
    free(pb.pairs);
    return rc;
  }
  return ks_pattern_finish(&pb, (int64_t)m * m, (int64_t)m * m, A);
}

/* A fixed permutation handed to KLU by its user-ordering hook. */
static const int64_t *given_perm;
static SuiteSparse_long given_order(SuiteSparse_long n, SuiteSparse_long *Ap, SuiteSparse_long *Ai,
                                    SuiteSparse_long *Perm, klu_l_common *Common) {
  for (SuiteSparse_long k = 0; k < n; k++) Perm[k] = given_perm[k];
  return -1; /* no estimate */
}

/* nnz(L) of KLU on the grid with the symmetric positive definite Laplacian
 * values (no pivoting away from the diagonal) in the order of callback f. */
static int64_t grid_lnz(const ks_csc *A, SuiteSparse_long (*f)(SuiteSparse_long, SuiteSparse_long *,
                                                             SuiteSparse_long *, SuiteSparse_long *,
                                                             klu_l_common *)) {
  double *val = malloc(sizeof(double) * (size_t)A->nnz);
  for (int64_t j = 0; j < A->ncol; j++)
    for (int64_t p = A->colptr[j]; p < A->colptr[j + 1]; p++) val[p] = A->rowind[p] == j ? 4.5 : -1.0;
  klu_l_common c;
  klu_l_defaults(&c);
  c.btf = 0;
  c.ordering = 3;
  c.user_order = f;
  klu_l_symbolic *sym = klu_l_analyze(A->ncol, A->colptr, A->rowind, &c);
  klu_l_numeric *num = sym ? klu_l_factor(A->colptr, A->rowind, val, sym, &c) : NULL;
  int64_t lnz = num ? num->lnz : -1;
  CHECK(num && c.noffdiag == 0, "grid: pivots off the diagonal");
  if (num) klu_l_free_numeric(&num, &c);
  if (sym) klu_l_free_symbolic(&sym, &c);
  free(val);
  return lnz;
}

/* The permutation convention: KLU factors with the METIS order in the fill
 * the callback counted, much less than with the inverse permutation or the
 * natural order. */
static void test_grid(void) {
  const int m = 48;
  ks_csc A = {0};
  if (grid_pattern(m, &A)) { CHECK(0, "grid pattern"); return; }
  int64_t n = A.ncol, *perm = malloc(sizeof(int64_t) * (size_t)n), *inv = malloc(sizeof(int64_t) * (size_t)n);
  double est = 0;
  CHECK(!ks_ordering_metis(n, A.colptr, A.rowind, perm, &est), "metis");
  CHECK(is_perm(n, perm), "metis permutation");
  for (int64_t k = 0; k < n; k++) inv[perm[k]] = k;
  int64_t l_metis = grid_lnz(&A, ks_ordering_metis_klu);
  given_perm = perm;
  int64_t l_given = grid_lnz(&A, given_order);
  given_perm = inv;
  int64_t l_inv = grid_lnz(&A, given_order);
  int64_t l_nat = grid_lnz(&A, ks_ordering_given_klu);
  /* the natural callback's estimate, for the banded order */
  double est_nat = (double)ks_ordering_given_klu(n, A.colptr, A.rowind, inv, NULL);
  printf("grid %dx%d: nnz(L) metis %lld (counted %.0f), as given %lld, inverse %lld, natural %lld (counted "
         "%.0f)\n",
         m, m, (long long)l_metis, est, (long long)l_given, (long long)l_inv, (long long)l_nat, est_nat);
  CHECK(l_metis == (int64_t)est && l_given == l_metis, "METIS fill %lld, counted %.0f, given %lld",
        (long long)l_metis, est, (long long)l_given);
  CHECK(l_nat == (int64_t)est_nat, "natural fill %lld, counted %.0f", (long long)l_nat, est_nat);
  CHECK(2 * l_metis < l_inv && 2 * l_metis < l_nat, "METIS order not applied as P[k] = old index");
  free(perm);
  free(inv);
  ks_csc_free(&A);
}

/* x = A⁻¹ b with SUNDIALS' KLU solver and an ordering; 0 or -1. */
static int sundials_solve(const ks_csc *A, const double *val, const double *b, double *x, int ordering,
                          const ks_matrix_order *given, long *sym_ordering) {
  SUNContext ctx;
  if (SUNContext_Create(NULL, &ctx)) return -1;
  int64_t n = A->ncol;
  SUNMatrix M = SUNSparseMatrix(n, n, A->nnz, CSC_MAT, ctx);
  N_Vector vb = N_VNew_Serial(n, ctx), vx = N_VNew_Serial(n, ctx);
  SUNLinearSolver LS = M && vb && vx ? SUNLinSol_KLU(vx, M, ctx) : NULL;
  int rc = -1;
  if (LS) {
    memcpy(SUNSparseMatrix_IndexPointers(M), A->colptr, sizeof(int64_t) * (size_t)(n + 1));
    memcpy(SUNSparseMatrix_IndexValues(M), A->rowind, sizeof(int64_t) * (size_t)A->nnz);
    memcpy(SUNSparseMatrix_Data(M), val, sizeof(double) * (size_t)A->nnz);
    memcpy(N_VGetArrayPointer(vb), b, sizeof(double) * (size_t)n);
    if (!ks_ordering_apply_sunklu_given(LS, ordering, given) && !SUNLinSolInitialize(LS) && !SUNLinSolSetup(LS, M) &&
        !SUNLinSolSolve(LS, M, vx, vb, 0.0)) {
      memcpy(x, N_VGetArrayPointer(vx), sizeof(double) * (size_t)n);
      *sym_ordering = SUNLinSol_KLUGetSymbolic(LS)->ordering;
      rc = 0;
    }
  }
  if (LS) SUNLinSolFree(LS);
  if (vb) N_VDestroy(vb);
  if (vx) N_VDestroy(vx);
  if (M) SUNMatDestroy(M);
  SUNContext_Free(&ctx);
  return rc;
}

/* Random values in the pattern, each diagonal entry above the absolute sums
 * of its row and of its column. */
static void dominant_values(const ks_csc *A, double *val) {
  int64_t n = A->ncol;
  double *sum = calloc((size_t)n, sizeof(double));
  for (int64_t j = 0; j < n; j++)
    for (int64_t p = A->colptr[j]; p < A->colptr[j + 1]; p++)
      if (A->rowind[p] != j) {
        val[p] = tu_rnd();
        sum[j] += fabs(val[p]);
        sum[A->rowind[p]] += fabs(val[p]);
      }
  for (int64_t j = 0; j < n; j++)
    for (int64_t p = A->colptr[j]; p < A->colptr[j + 1]; p++)
      if (A->rowind[p] == j) val[p] = (tu_rnd() < 0 ? -1 : 1) * (1.0 + sum[j] * (1.5 + 0.5 * tu_rnd()));
  free(sum);
}

/* y = A x. */
static void matvec(const ks_csc *A, const double *val, const double *x, double *y) {
  memset(y, 0, sizeof(double) * (size_t)A->nrow);
  for (int64_t j = 0; j < A->ncol; j++)
    for (int64_t p = A->colptr[j]; p < A->colptr[j + 1]; p++) y[A->rowind[p]] += val[p] * x[j];
}

/* max |a - b| / max |b|. */
static double rel_diff(int64_t n, const double *a, const double *b) {
  double d = 0, s = 0;
  for (int64_t i = 0; i < n; i++) {
    d = fmax(d, fabs(a[i] - b[i]));
    s = fmax(s, fabs(b[i]));
  }
  return d / (s > 0 ? s : 1);
}

/* The configurations: ordering, body level (a given order, BTF off), BTF. The
 * matrix's own order ([q | v | λ | μ]) is left out: its fill grows as n². */
static const int configs[][3] = {{KS_ORDER_METIS, 1, 0}, {KS_ORDER_AMD, 1, 0},    {KS_ORDER_NATURAL, 1, 0},
                                 {KS_ORDER_METIS, 0, 1}, {KS_ORDER_AMD, 0, 1},    {KS_ORDER_COLAMD, 0, 1},
                                 {KS_ORDER_METIS, 0, 0}, {KS_ORDER_AMD, 0, 0},    {KS_ORDER_COLAMD, 0, 0}};
#define NCONF ((int)(sizeof configs / sizeof configs[0]))

/* KLU on (A, val) in an ordering; b solved into x. Fills the counts; 0 or -1. */
static int klu_run(const char *label, const ks_csc *A, const double *val, const double *b, double *x,
                   int ordering, const ks_matrix_order *given, int btf, klu_l_common *c, klu_l_symbolic **sym,
                   klu_l_numeric **num) {
  int64_t n = A->ncol;
  const char *name = ks_ordering_name(ordering);
  klu_l_defaults(c);
  CHECK(!ks_ordering_apply_klu_given(c, ordering, given), "%s: apply %s", label, name);
  if (!given) c->btf = btf;
  *num = NULL;
  *sym = klu_l_analyze(n, A->colptr, A->rowind, c);
  CHECK(*sym != NULL, "%s %s btf %d: analyse, status %ld", label, name, btf, (long)c->status);
  if (!*sym) return -1;
  CHECK(is_perm(n, (*sym)->P) && is_perm(n, (*sym)->Q), "%s %s: P, Q not permutations", label, name);
  CHECK((*sym)->ordering == c->ordering, "%s %s: ordering %ld", label, name, (long)(*sym)->ordering);
  *num = klu_l_factor(A->colptr, A->rowind, (double *)val, *sym, c);
  CHECK(*num != NULL && c->status == KLU_OK, "%s %s btf %d: factor, status %ld", label, name, btf,
        (long)c->status);
  if (!*num) {
    klu_l_free_symbolic(sym, c);
    return -1;
  }
  memcpy(x, b, sizeof(double) * (size_t)n);
  CHECK(klu_l_solve(*sym, *num, n, 1, x, c), "%s %s: solve", label, name);
  return 0;
}

/* max |A x - b| / max |b|. */
static double residual(const ks_csc *A, const double *val, const double *x, const double *b, double *work) {
  matvec(A, val, x, work);
  return rel_diff(A->nrow, work, b);
}

/* The orders of the bodies and of the KKT unknowns are permutations. */
static void check_orders(const char *label, const ks_model *m, const ks_maximal *e) {
  int *order = malloc(sizeof(int) * ((size_t)m->nbody + 1));
  for (int o = KS_ORDER_METIS; o <= KS_ORDER_NATURAL; o++) {
    const char *name = ks_ordering_name(o);
    int rc = ks_body_order(m, o, order);
    if (o == KS_ORDER_COLAMD) {
      CHECK(rc == KS_ERR_ARGUMENT, "%s: colamd has no body order", label);
      continue;
    }
    int64_t *p64 = malloc(sizeof(int64_t) * ((size_t)m->nbody + 1));
    for (int k = 0; k < m->nbody; k++) p64[k] = order[k];
    CHECK(!rc && is_perm(m->nbody, p64), "%s %s: body order", label, name);
    free(p64);
    ks_matrix_order ko, no;
    CHECK(!ks_kkt_order_init(&ko, m, o) && ko.n == m->nv + m->nrow_active && is_perm(ko.n, ko.perm),
          "%s %s: KKT order", label, name);
    CHECK(!ks_newton_order_init(&no, e, o) && no.n == e->ny && is_perm(no.n, no.perm), "%s %s: Newton order",
          label, name);
    ks_matrix_order_free(&ko);
    ks_matrix_order_free(&no);
  }
  ks_matrix_order none;
  CHECK(!ks_newton_order_init(&none, e, KS_ORDER_COLAMD) && !none.perm, "%s: colamd Newton order", label);
  /* AUTO: a concrete ordering for the model, and the same order as that one */
  int a = ks_ordering_resolve_model(KS_ORDER_AUTO, m);
  CHECK(a >= KS_ORDER_METIS && a <= KS_ORDER_NATURAL, "%s: auto resolves to %d", label, a);
  ks_matrix_order oa = {0, NULL}, ob = {0, NULL};
  if (!ks_newton_order_init(&oa, e, KS_ORDER_AUTO) && !ks_newton_order_init(&ob, e, a)) {
    CHECK(!oa.perm == !ob.perm && (!oa.perm || !memcmp(oa.perm, ob.perm, sizeof(int64_t) * (size_t)oa.n)),
          "%s: auto order is %s's", label, ks_ordering_name(a));
    printf("%s: auto = %s\n", label, ks_ordering_name(a));
  }
  ks_matrix_order_free(&oa);
  ks_matrix_order_free(&ob);
  free(order);
}

/* Every ordering on the Newton-matrix pattern of model m: random diagonally
 * dominant values (same solution for all), then the Newton matrix's own
 * values at the initial state (zero λ, μ diagonals: body-level orders must
 * keep the pivots on the diagonal), and the KKT matrix: small residuals. */
static void check_pattern(const char *label, const ks_model *m, int pattern_real) {
  ks_maximal e;
  ks_newton_matrix nm;
  if (ks_maximal_init(&e, m) || ks_newton_matrix_init(&nm, &e)) { CHECK(0, "%s: init", label); return; }
  check_orders(label, m, &e);
  const ks_csc *A = &nm.A;
  int64_t n = A->ncol;
  double *val = malloc(sizeof(double) * (size_t)A->nnz), *val2 = malloc(sizeof(double) * (size_t)A->nnz);
  double *xt = malloc(sizeof(double) * (size_t)n), *b = malloc(sizeof(double) * (size_t)n);
  double *b2 = malloc(sizeof(double) * (size_t)n), *x = malloc(sizeof(double) * (size_t)n);
  double *xref = malloc(sizeof(double) * (size_t)n), *work = malloc(sizeof(double) * (size_t)n);
  int64_t *perm = malloc(sizeof(int64_t) * (size_t)n);
  dominant_values(A, val);
  dominant_values(A, val2);
  for (int64_t i = 0; i < n; i++) xt[i] = tu_rnd();
  matvec(A, val, xt, b);
  matvec(A, val2, xt, b2);
  int have_ref = 0;
  for (int k = 0; k < NCONF; k++) {
    int ord = configs[k][0], body = configs[k][1], btf = configs[k][2];
    const char *name = ks_ordering_name(ord);
    ks_matrix_order o = {0, NULL};
    if (body) CHECK(!ks_newton_order_init(&o, &e, ord), "%s %s: order", label, name);
    klu_l_common c;
    klu_l_symbolic *sym;
    klu_l_numeric *num;
    if (body || ord == KS_ORDER_METIS) { /* the callback on the whole matrix */
      klu_l_defaults(&c);
      ks_ordering_apply_klu_given(&c, ord, body ? &o : NULL);
      SuiteSparse_long lnz = c.user_order(n, A->colptr, A->rowind, perm, &c);
      CHECK(lnz != 0 && is_perm(n, perm), "%s %s: callback permutation", label, name);
      CHECK(lnz == -1 || lnz >= n, "%s %s: callback count %ld", label, name, (long)lnz);
    }
    if (klu_run(label, A, val, b, x, ord, body ? &o : NULL, btf, &c, &sym, &num)) {
      ks_matrix_order_free(&o);
      continue;
    }
    if (!have_ref) {
      memcpy(xref, x, sizeof(double) * (size_t)n);
      have_ref = 1;
    }
    double d_true = rel_diff(n, x, xt), d_ref = rel_diff(n, x, xref);
    CHECK(d_true < 1e-10 && d_ref < 1e-10, "%s %s body %d btf %d: solution off by %.3g (true), %.3g (first)",
          label, name, body, btf, d_true, d_ref);
    printf("%s: n %lld nnz %lld %-7s %-7s btf %d blocks %ld lu_nnz %lld (%.2f nnz) estimate %.0f, "
           "|x - x_true| %.1e\n",
           label, (long long)n, (long long)A->nnz, name, body ? "body" : "pattern", (int)c.btf,
           (long)sym->nblocks, (long long)lu_nnz(num, n), (double)lu_nnz(num, n) / (double)A->nnz, sym->lnz,
           d_true);
    /* refactor with other values in the same pattern */
    CHECK(klu_l_refactor(A->colptr, A->rowind, val2, sym, num, &c), "%s %s: refactor", label, name);
    memcpy(x, b2, sizeof(double) * (size_t)n);
    CHECK(klu_l_solve(sym, num, n, 1, x, &c), "%s %s: solve after refactor", label, name);
    d_true = rel_diff(n, x, xt);
    CHECK(d_true < 1e-10, "%s %s body %d btf %d: refactored solution off by %.3g", label, name, body, btf, d_true);
    klu_l_free_numeric(&num, &c);
    klu_l_free_symbolic(&sym, &c);
    ks_matrix_order_free(&o);
  }
  /* the same through SUNDIALS' KLU solver */
  for (int ord = KS_ORDER_METIS; ord <= KS_ORDER_NATURAL; ord++) {
    long sym_ord = -1;
    const char *name = ks_ordering_name(ord);
    ks_matrix_order o;
    ks_newton_order_init(&o, &e, ord);
    int rc = sundials_solve(A, val, b, x, ord, &o, &sym_ord);
    CHECK(!rc, "%s %s: SUNLinSol_KLU setup/solve", label, name);
    long want = ord == KS_ORDER_COLAMD ? 1 : 3;
    CHECK(rc || sym_ord == want, "%s %s: SUNDIALS analysed with ordering %ld", label, name, sym_ord);
    double d = rc ? 1 : rel_diff(n, x, xt);
    CHECK(d < 1e-10, "%s %s: SUNDIALS solution off by %.3g", label, name, d);
    ks_matrix_order_free(&o);
  }
  /* the Newton matrix's own values: zero multiplier diagonals */
  double *y = calloc((size_t)n, sizeof(double)), *yp = calloc((size_t)n, sizeof(double));
  memcpy(y, m->q0, sizeof(double) * (size_t)m->nq);
  memcpy(y + e.off_v, m->v0, sizeof(double) * (size_t)m->nv);
  ks_maximal_residual(&e, 0.0, y, yp, work);
  ks_newton_matrix_fill(&nm, &e, 0.0, 100.0, y, yp, work, val);
  matvec(A, val, xt, b);
  for (int k = 0; k < NCONF; k++) {
    int ord = configs[k][0], body = configs[k][1], btf = configs[k][2];
    if (!body && ord != KS_ORDER_COLAMD && !pattern_real) continue; /* pattern METIS, AMD: slow when big */
    ks_matrix_order o = {0, NULL};
    if (body) ks_newton_order_init(&o, &e, ord);
    klu_l_common c;
    klu_l_symbolic *sym;
    klu_l_numeric *num;
    if (!klu_run(label, A, val, b, x, ord, body ? &o : NULL, btf, &c, &sym, &num)) {
      double r = residual(A, val, x, b, work);
      printf("%s (Newton values): %-7s %-7s btf %d lu_nnz %lld (%.2f nnz) off-diagonal pivots %ld residual "
             "%.1e\n",
             label, ks_ordering_name(ord), body ? "body" : "pattern", (int)c.btf, (long long)lu_nnz(num, n),
             (double)lu_nnz(num, n) / (double)A->nnz, (long)c.noffdiag, r);
      CHECK(r < 1e-9, "%s %s: Newton-matrix residual %.3g", label, ks_ordering_name(ord), r);
      /* the pattern-level symmetric orders pivot off the diagonal at most multiplier columns */
      CHECK(!body || c.noffdiag <= n / 100, "%s %s body: %ld pivots off the diagonal", label,
            ks_ordering_name(ord), (long)c.noffdiag);
      klu_l_free_numeric(&num, &c);
      klu_l_free_symbolic(&sym, &c);
    }
    ks_matrix_order_free(&o);
  }
  /* the KKT matrix (mass-weighted, as for consistent accelerations) */
  double *vdot = malloc(sizeof(double) * ((size_t)m->nv + 1));
  double *lam = malloc(sizeof(double) * ((size_t)m->nrow_active + 1));
  CHECK(!ks_maximal_accelerations(&e, 0.0, m->q0, m->v0, vdot, lam), "%s: accelerations", label);
  const ks_csc *K = &e.kkt.A;
  int64_t nk = K->ncol;
  double *kb = malloc(sizeof(double) * (size_t)nk), *kx = malloc(sizeof(double) * (size_t)nk);
  double *kw = malloc(sizeof(double) * (size_t)nk);
  matvec(K, e.kkt.val, xt, kb);
  for (int ord = KS_ORDER_METIS; ord <= KS_ORDER_NATURAL; ord++) {
    ks_matrix_order o;
    CHECK(!ks_kkt_order_init(&o, m, ord), "%s: KKT order", label);
    klu_l_common c;
    klu_l_symbolic *sym;
    klu_l_numeric *num;
    if (!klu_run(label, K, e.kkt.val, kb, kx, ord, o.perm ? &o : NULL, 1, &c, &sym, &num)) {
      double r = residual(K, e.kkt.val, kx, kb, kw);
      printf("%s (KKT): %-7s lu_nnz %lld off-diagonal pivots %ld residual %.1e\n", label, ks_ordering_name(ord),
             (long long)lu_nnz(num, nk), (long)c.noffdiag, r);
      CHECK(r < 1e-9, "%s %s: KKT residual %.3g", label, ks_ordering_name(ord), r);
      klu_l_free_numeric(&num, &c);
      klu_l_free_symbolic(&sym, &c);
    }
    ks_matrix_order_free(&o);
  }
  free(vdot); free(lam); free(kb); free(kx); free(kw); free(y); free(yp);
  free(val); free(val2); free(xt); free(b); free(b2); free(x); free(xref); free(work); free(perm);
  ks_newton_matrix_free(&nm);
  ks_maximal_free(&e);
}

/* Load (text or file), compile, check. */
static void check_scene(const char *label, const char *text_or_path, int is_path) {
  ks_scene *s = NULL;
  ks_model *m = NULL;
  ks_error err = {0};
  int rc = is_path ? ks_scene_load_file(text_or_path, &s, &err)
                   : ks_scene_load_string(text_or_path, "<ordering>", &s, &err);
  if (!rc) rc = ks_model_compile(s, &m, &err);
  CHECK(!rc, "%s: %s", label, err.text);
  if (!rc) check_pattern(label, m, 1);
  ks_model_free(&m);
  ks_scene_free(&s);
}

/* Chains of n rods from the generator, and two separate 3-rod pendulums. */
static void test_chain(void) {
  static const long sizes[] = {1, 2, 3, 10, 100, 1000};
  for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
    ks_scene *s = NULL;
    ks_model *m = NULL;
    ks_error err = {0};
    int rc = ks_gen_chain_scene(sizes[k], &s, &err);
    if (!rc) rc = ks_model_compile(s, &m, &err);
    CHECK(!rc, "chain %ld: %s", sizes[k], err.text);
    char label[64];
    snprintf(label, sizeof label, "chain%ld", sizes[k]);
    if (!rc) check_pattern(label, m, sizes[k] <= 10);
    ks_model_free(&m);
    ks_scene_free(&s);
  }
  char json[8192];
  int len = snprintf(json, sizeof json, "{\"gravity\":[0,-9.81,0],\"bodies\":[");
  for (int c = 0; c < 2; c++)
    for (int i = 0; i < 3; i++)
      len += snprintf(json + len, sizeof json - (size_t)len,
                      "%s{\"name\":\"r%d%d\",\"mass\":1,\"inertia\":[0.0001,0.0833,0.0833],\"position\":[%g,%d,0]}",
                      c || i ? "," : "", c, i, i + 0.5, 2 * c);
  len += snprintf(json + len, sizeof json - (size_t)len, "],\"joints\":[");
  for (int c = 0; c < 2; c++)
    for (int i = 0; i < 3; i++) {
      char parent[16];
      if (i) snprintf(parent, sizeof parent, "r%d%d", c, i - 1);
      else snprintf(parent, sizeof parent, "ground");
      len += snprintf(json + len, sizeof json - (size_t)len,
                      "%s{\"name\":\"p%d%d\",\"type\":\"revolute\",\"parent\":\"%s\",\"child\":\"r%d%d\","
                      "\"parent_frame\":{\"position\":[%g,%d,0]},\"child_frame\":{\"position\":[-0.5,0,0]}}",
                      c || i ? "," : "", c, i, parent, c, i, i ? 0.5 : 0.0, i ? 0 : 2 * c);
    }
  snprintf(json + len, sizeof json - (size_t)len, "]}");
  check_scene("two_chains", json, 0);
}

/* Backward error |A x - b|_inf / (|A|_inf |x|_inf + |b|_inf) of a dense 2 x 2 system. */
static double backward_error_2(const double A[4], const double *x, const double *b) {
  double r = 0, na = 0, nx = fmax(fabs(x[0]), fabs(x[1])), nb = fmax(fabs(b[0]), fabs(b[1]));
  for (int i = 0; i < 2; i++) {
    r = fmax(r, fabs(A[i] * x[0] + A[2 + i] * x[1] - b[i]));
    na = fmax(na, fabs(A[i]) + fabs(A[2 + i]));
  }
  return r / (na * nx + nb);
}

/* Set the values of the full 2 x 2 CSC matrix J (column-major a), set up the
 * solver, solve for b = (1, 2); the backward error, or 1 on a failure. */
static double setup_solve_2(SUNLinearSolver LS, SUNMatrix J, const double a[4], SUNContext ctx) {
  memcpy(SUNSparseMatrix_Data(J), a, 4 * sizeof(double));
  if (SUNLinSolSetup(LS, J)) return 1.0;
  N_Vector x = N_VNew_Serial(2, ctx), b = N_VNew_Serial(2, ctx);
  double *bb = N_VGetArrayPointer(b), err = 1.0;
  bb[0] = 1.0;
  bb[1] = 2.0;
  if (!SUNLinSolSolve(LS, J, x, b, 0.0)) err = backward_error_2(a, N_VGetArrayPointer(x), bb);
  N_VDestroy(x);
  N_VDestroy(b);
  return err;
}

/* Refactorisations in ks_klu_solver: kept for a saddle point whose pivot ratio
 * is 1e-14 by its scaling alone (a fresh factorisation has the same ratio and
 * no pivot growth), replaced by a full factorisation when the values change so
 * that the first factorisation's pivots meet a 1e-10 pivot (growth 1e10). The
 * solutions have backward errors at round-off (1e-15 allowed: 2 x 2, a few
 * operations each of relative error 1.1e-16). */
static void test_refactor(void) {
  SUNContext ctx;
  if (SUNContext_Create(NULL, &ctx)) { CHECK(0, "context"); return; }
  for (int kase = 0; kase < 2; kase++) {
    SUNLinearSolver LS = ks_klu_solver_new(ctx, 2, NULL, NULL);
    SUNMatrix J = SUNSparseMatrix(2, 2, 4, CSC_MAT, ctx);
    sunindextype *cp = SUNSparseMatrix_IndexPointers(J), *ri = SUNSparseMatrix_IndexValues(J);
    cp[0] = 0, cp[1] = 2, cp[2] = 4, ri[0] = 0, ri[1] = 1, ri[2] = 0, ri[3] = 1;
    /* column-major values: case 0 [[1, b], [b, 0]] with b = 1e-14, then 2 and 1.5e-14;
     * case 1 [[1, 0.1], [0.1, 1]] (diagonal pivots in any column order), then
     * [[1e-10, 1], [1, 1e-10]] (the diagonal pivots are 1e-10) */
    static const double first[2][4] = {{1, 1e-14, 1e-14, 0}, {1, 0.1, 0.1, 1}};
    static const double second[2][4] = {{2, 1.5e-14, 1.5e-14, 0}, {1e-10, 1, 1, 1e-10}};
    double e1 = setup_solve_2(LS, J, first[kase], ctx);
    double e2 = setup_solve_2(LS, J, second[kase], ctx);
    ks_klu_counts c;
    ks_klu_solver_counts(LS, &c);
    CHECK(e1 < 1e-15 && e2 < 1e-15, "refactor case %d: backward errors %.3g, %.3g", kase, e1, e2);
    if (kase == 0)
      CHECK(c.factors == 1 && c.refactors == 1 && c.rejected == 0,
            "scaled saddle point: factors %ld refactors %ld rejected %ld (the refactorisation is kept)",
            c.factors, c.refactors, c.rejected);
    else
      CHECK(c.factors == 2 && c.refactors == 0 && c.rejected == 1,
            "stale pivots: factors %ld refactors %ld rejected %ld (replaced by a full factorisation)",
            c.factors, c.refactors, c.rejected);
    CHECK(c.solves == 2 && c.lu_nnz >= 3, "counts: solves %ld, nnz(L+U) %lld", c.solves, (long long)c.lu_nnz);
    SUNLinSolFree(LS);
    SUNMatDestroy(J);
  }
  SUNContext_Free(&ctx);
}

int main(int argc, char **argv) {
  tu_rnd_seed(0x9E3779B97F4A7C15ULL); /* the sequence these tests were written with */
  if (argc < 2) return 2;
  if (!strcmp(argv[1], "parse")) {
    test_parse();
  } else if (!strcmp(argv[1], "grid")) {
    test_grid();
  } else if (!strcmp(argv[1], "chain")) {
    test_chain();
  } else if (!strcmp(argv[1], "refactor")) {
    test_refactor();
  } else if (!strcmp(argv[1], "rhombic") && argc == 3) {
    char path[4096];
    snprintf(path, sizeof path, "%s/rhombic_linkage.json", argv[2]);
    check_scene("rhombic", path, 1);
  } else {
    return 2;
  }
  return tu_result(argv[1]);
}
