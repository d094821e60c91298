/* KLU orderings on the maximal engine's Newton matrix (issue #4): for chains
 * (ks_gen_chain_scene) and ladders (`kanesim gen ladder`, skipped when that
 * fails) of N = 10² ... 10⁵ rods, each ordering (metis, amd, colamd,
 * natural) with KLU's BTF on and off: symbolic analysis, factorisation,
 * refactorisation and solve times (medians of repeats) and the fill, on the
 * Newton matrix's values at the initial state (cj = 100: its λ and μ
 * diagonals are zero, so KLU pivots as it does while stepping).
 *
 *   build/bench/bench_ordering [--sizes 100,1000,10000,100000] [--ladder-sizes LIST]
 *       [--reps 5] [--limit 2400] [--max-ny 3000000] [--cli build/bin/kanesim]
 *       [--table bench/results/ordering.md] [--from-log FILE]
 *
 * --from-log FILE: write the table from the bench= lines of an earlier run
 * (its stdout) instead of measuring.
 *
 * A factorisation over 1 s is repeated 3 times, one over 5 s once.
 * Each case (topology, N) runs in a child process with a time limit (--limit
 * seconds for loading, compiling and all orderings), so a model that cannot
 * be compiled in time is reported as skipped; so is one with more than --max-ny
 * unknowns (memory: the 10⁵-rung ladder has 7.6 M unknowns, 2.4 x 10⁸ nonzeros
 * and would need some 20 GB with its LU factors). Prints one line per ordering:
 *   bench=ordering case=chain n=N ordering=O btf=B analyze_s= factor_s= refactor_s= solve_s= lu_nnz= ...
 * lu_nnz: entries of L + U (+ the off-diagonal blocks of the BTF form), the
 * unit diagonal of L not counted. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "kanesim/model.h"
#include "kanesim/scene.h"
#include "model/maximal.h"
#include "engine/maximal/newton_matrix.h"
#include "solver/ordering.h"

#ifndef KS_CLI_PATH
#define KS_CLI_PATH "kanesim"
#endif

static const char *cli_path = KS_CLI_PATH; /* for `kanesim gen` */

/* One measurement. */
typedef struct {
  char topo[8];
  long n;
  int ordering, body, btf, status; /* body: body-level order; status 0 measured, 1 skipped (fill),
                                      2 failed, 3 skipped (too slow at the size before) */
  long long ny, nnz, lu_nnz;
  long noffdiag, nblocks;
  double analyze_s, factor_s, refactor_s, solve_s; /* CPU seconds, medians */
  double factor_wall_s, refactor_wall_s, refactor_min_s; /* wall medians; fastest refactor (CPU) */
  double resid, compile_s;
} record;

/* The end of a case's stream (or why it stopped). */
#define REC_DONE 99

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* CPU time of this thread: KLU runs on one, and this is what other work on
 * the machine disturbs least. */
static double cpu_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Wall and CPU clocks together. */
typedef struct {
  double wall, cpu;
} stamp;
static stamp stamp_now(void) {
  stamp st = {now(), cpu_now()};
  return st;
}
/* Seconds since s0 into w[k] (wall) and c[k] (CPU). */
static void lap(stamp s0, double *w, double *c, int k) {
  stamp s1 = stamp_now();
  w[k] = s1.wall - s0.wall;
  c[k] = s1.cpu - s0.cpu;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* Median of t (n), reordered. */
static double median(double *t, int n) {
  qsort(t, (size_t)n, sizeof(double), cmp_double);
  return n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
}

/* Whole output of a command, NUL-terminated (NULL on failure). */
static char *read_command(const char *cmd) {
  FILE *p = popen(cmd, "r");
  if (!p) return NULL;
  size_t cap = 1 << 20, len = 0;
  char *buf = malloc(cap);
  while (buf) {
    if (len + 65536 + 1 > cap) {
      char *nb = realloc(buf, cap *= 2);
      if (!nb) {
        free(buf);
        buf = NULL;
        break;
      }
      buf = nb;
    }
    size_t k = fread(buf + len, 1, 65536, p);
    len += k;
    if (k == 0) break;
  }
  int st = pclose(p);
  if (!buf || st != 0) {
    free(buf);
    return NULL;
  }
  buf[len] = 0;
  return buf;
}

/* The scene of a case. */
static int load_case(const char *topo, long n, const char *cli, ks_scene **s, ks_error *err) {
  if (!strcmp(topo, "chain")) return ks_gen_chain_scene(n, s, err);
  char cmd[4200];
  snprintf(cmd, sizeof cmd, "'%s' gen %s --n %ld 2>/dev/null", cli, topo, n);
  char *text = read_command(cmd);
  if (!text) return ks_error_set(err, KS_ERR_UNSUPPORTED, "`kanesim gen %s` failed or is absent", topo);
  int rc = ks_scene_load_string(text, "<gen>", s, err);
  free(text);
  return rc;
}

/* y = A x. */
static void matvec(const ks_csc *A, const double *val, const double *x, double *y) {
  memset(y, 0, sizeof(double) * (size_t)A->nrow);
  for (int64_t j = 0; j < A->ncol; j++)
    for (int64_t p = A->colptr[j]; p < A->colptr[j + 1]; p++) y[A->rowind[p]] += val[p] * x[j];
}

static void emit(int fd, const record *r) {
  const char *p = (const char *)r;
  size_t left = sizeof *r;
  while (left) {
    ssize_t k = write(fd, p, left);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return;
    p += k;
    left -= (size_t)k;
  }
}

static const char *skip_text(int status) {
  return status == 1 ? "fill_over_32_nnz" : status == 3 ? "too_slow_at_smaller_n" : "klu_failed";
}

static void print_record(const record *r) {
  if (r->status == 0)
    printf("bench=ordering case=%s n=%ld ordering=%s level=%s btf=%d ny=%lld nnz=%lld analyze_s=%.6f "
           "factor_s=%.6f refactor_s=%.6f solve_s=%.6f refactor_min_s=%.6f factor_wall_s=%.6f "
           "refactor_wall_s=%.6f lu_nnz=%lld fill=%.3f offdiag_pivots=%ld blocks=%ld resid=%.1e\n",
           r->topo, r->n, ks_ordering_name(r->ordering), r->body ? "body" : "pattern", r->btf, r->ny, r->nnz,
           r->analyze_s, r->factor_s, r->refactor_s, r->solve_s, r->refactor_min_s, r->factor_wall_s,
           r->refactor_wall_s, r->lu_nnz, (double)r->lu_nnz / (double)r->nnz, r->noffdiag, r->nblocks, r->resid);
  else
    printf("bench=ordering case=%s n=%ld ordering=%s level=%s btf=%d ny=%lld nnz=%lld skipped=%s\n", r->topo,
           r->n, ks_ordering_name(r->ordering), r->body ? "body" : "pattern", r->btf, r->ny, r->nnz,
           skip_text(r->status));
  fflush(stdout);
}

/* One ordering on (A, val, val2): times, fill, residual of the solve. */
static void measure(record *r, const ks_csc *A, const double *val, const double *val2, const double *b,
                    const ks_maximal *e, int reps) {
  int64_t n = A->ncol;
  double *t = malloc(sizeof(double) * (size_t)(2 * reps + 1)), *tw = malloc(sizeof(double) * (size_t)(2 * reps + 1));
  double *x = malloc(sizeof(double) * (size_t)n), *ax = malloc(sizeof(double) * (size_t)n);
  klu_l_common c;
  klu_l_defaults(&c);
  ks_matrix_order o = {0, NULL};
  r->status = 2;
  if (r->body && ks_newton_order_init(&o, e, r->ordering)) goto out;
  ks_ordering_apply_klu_given(&c, r->ordering, &o);
  if (!r->body) c.btf = r->btf;
  r->btf = (int)c.btf;
  if (o.perm) { /* a given order can fill too much: count first */
    int64_t *perm = malloc(sizeof(int64_t) * (size_t)n);
    SuiteSparse_long est = perm ? ks_ordering_given_klu(n, A->colptr, A->rowind, perm, &c) : -1;
    free(perm);
    if (est < 0) {
      r->status = 1;
      goto out;
    }
  }
  klu_l_symbolic *sym = NULL;
  int ra = reps < 3 ? reps : 3, rr = 2 * reps;
  for (int k = 0; k < ra; k++) {
    if (sym) klu_l_free_symbolic(&sym, &c);
    stamp s0 = stamp_now();
    sym = klu_l_analyze(n, A->colptr, A->rowind, &c);
    lap(s0, tw, t, k);
    if (!sym) goto out;
  }
  r->analyze_s = median(t, ra);
  r->nblocks = sym->nblocks;
  klu_l_numeric *num = NULL;
  for (int k = 0; k < reps; k++) {
    if (num) klu_l_free_numeric(&num, &c);
    stamp s0 = stamp_now();
    num = klu_l_factor(A->colptr, A->rowind, (double *)val, sym, &c);
    lap(s0, tw, t, k);
    if (!num || c.status != KLU_OK) {
      if (num) klu_l_free_numeric(&num, &c);
      klu_l_free_symbolic(&sym, &c);
      goto out;
    }
    if (k == 0 && t[0] > 5.0) reps = 1; /* slow: one of each is enough */
    else if (k == 0 && t[0] > 1.0 && reps > 3) reps = 3;
  }
  if (reps < 3) rr = reps;
  r->factor_s = median(t, reps);
  r->factor_wall_s = median(tw, reps);
  r->lu_nnz = num->lnz + num->unz - n + num->nzoff;
  r->noffdiag = c.noffdiag;
  int ok = 1;
  for (int k = 0; k < rr && ok; k++) { /* alternate the two value sets */
    stamp s0 = stamp_now();
    ok = (int)klu_l_refactor(A->colptr, A->rowind, (double *)(k % 2 ? val : val2), sym, num, &c);
    lap(s0, tw, t, k);
  }
  if (rr % 2) ok = ok && klu_l_refactor(A->colptr, A->rowind, (double *)val, sym, num, &c);
  r->refactor_s = median(t, rr);
  r->refactor_min_s = t[0];
  r->refactor_wall_s = median(tw, rr);
  for (int k = 0; k < reps && ok; k++) {
    memcpy(x, b, sizeof(double) * (size_t)n);
    stamp s0 = stamp_now();
    ok = (int)klu_l_solve(sym, num, n, 1, x, &c);
    lap(s0, tw, t, k);
  }
  if (ok) {
    r->solve_s = median(t, reps);
    matvec(A, val, x, ax);
    double d = 0, s = 0;
    for (int64_t i = 0; i < n; i++) {
      d = fmax(d, fabs(ax[i] - b[i]));
      s = fmax(s, fabs(b[i]));
    }
    r->resid = d / s;
    r->status = 0;
  }
  klu_l_free_numeric(&num, &c);
  klu_l_free_symbolic(&sym, &c);
out:
  ks_matrix_order_free(&o);
  free(t);
  free(tw);
  free(x);
  free(ax);
}

/* The configurations measured: (ordering, body level, btf). */
static const int configs[][3] = {
    {KS_ORDER_METIS, 1, 0},   {KS_ORDER_AMD, 1, 0},   {KS_ORDER_NATURAL, 1, 0}, {KS_ORDER_COLAMD, 0, 1},
    {KS_ORDER_COLAMD, 0, 0},  {KS_ORDER_METIS, 0, 1}, {KS_ORDER_METIS, 0, 0},   {KS_ORDER_AMD, 0, 1},
    {KS_ORDER_AMD, 0, 0}};
#define NCONFIG ((int)(sizeof configs / sizeof configs[0]))

/* A configuration whose factorisation took longer than SLOW_RATIO times the
 * fastest one's, or than SLOW_FACTOR_S, at one size is not tried at the next
 * (10 x larger). */
#define SLOW_RATIO 50.0
#define SLOW_FACTOR_S 30.0

/* A case in this (child) process: records to fd. slow (NCONFIG): configurations to skip. */
static int run_case(const char *topo, long n, const char *cli, int reps, const int *slow, long long max_ny,
                    int fd) {
  record r;
  memset(&r, 0, sizeof r);
  snprintf(r.topo, sizeof r.topo, "%s", topo);
  r.n = n;
  ks_scene *s = NULL;
  ks_model *m = NULL;
  ks_error err = {0};
  double t0 = now();
  int rc = load_case(topo, n, cli, &s, &err);
  if (!rc) rc = ks_model_compile(s, &m, &err);
  if (rc) {
    fprintf(stderr, "bench_ordering: %s n=%ld: %s\n", topo, n, err.text);
    return 1;
  }
  r.compile_s = now() - t0;
  ks_maximal e;
  ks_newton_matrix nm;
  if (ks_maximal_init(&e, m)) {
    fprintf(stderr, "bench_ordering: %s n=%ld: out of memory\n", topo, n);
    return 1;
  }
  if (e.ny > max_ny) {
    fprintf(stderr, "bench_ordering: %s n=%ld: %lld unknowns, over --max-ny %lld (memory)\n", topo, n,
            (long long)e.ny, (long long)max_ny);
    return 3;
  }
  if (ks_newton_matrix_init(&nm, &e)) {
    fprintf(stderr, "bench_ordering: %s n=%ld: out of memory\n", topo, n);
    return 1;
  }
  const ks_csc *A = &nm.A;
  int64_t ny = e.ny;
  double *y = calloc((size_t)ny, sizeof(double)), *yp = calloc((size_t)ny, sizeof(double));
  double *F0 = malloc(sizeof(double) * (size_t)ny), *b = malloc(sizeof(double) * (size_t)ny);
  double *val = calloc((size_t)A->nnz, sizeof(double)), *val2 = calloc((size_t)A->nnz, sizeof(double));
  double *ones = malloc(sizeof(double) * (size_t)ny);
  memcpy(y, m->q0, sizeof(double) * (size_t)m->nq);
  memcpy(y + e.off_v, m->v0, sizeof(double) * (size_t)m->nv);
  ks_maximal_residual(&e, 0.0, y, yp, F0);
  ks_newton_matrix_fill(&nm, &e, 0.0, 100.0, y, yp, F0, val);
  ks_newton_matrix_fill(&nm, &e, 0.0, 150.0, y, yp, F0, val2);
  for (int64_t i = 0; i < ny; i++) ones[i] = 1.0;
  matvec(A, val, ones, b);
  r.ny = ny;
  r.nnz = A->nnz;
  fprintf(stderr, "bench_ordering: %s n=%ld: ny %lld, nnz %lld, scene and model in %.1f s\n", topo, n,
          (long long)ny, (long long)A->nnz, r.compile_s);
  for (int k = 0; k < NCONFIG; k++) {
    r.ordering = configs[k][0];
    r.body = configs[k][1];
    r.btf = configs[k][2];
    r.analyze_s = r.factor_s = r.refactor_s = r.solve_s = r.resid = 0;
    r.factor_wall_s = r.refactor_wall_s = r.refactor_min_s = 0;
    r.lu_nnz = 0;
    r.noffdiag = r.nblocks = 0;
    if (slow[k]) r.status = 3;
    else measure(&r, A, val, val2, b, &e, reps);
    print_record(&r);
    emit(fd, &r);
  }
  free(y); free(yp); free(F0); free(b); free(val); free(val2); free(ones);
  ks_newton_matrix_free(&nm);
  ks_maximal_free(&e);
  ks_model_free(&m);
  ks_scene_free(&s);
  return 0;
}

/* Run a case in a child with a time limit; append its records. */
static void fork_case(const char *topo, long n, const char *cli, int reps, int limit, long long max_ny, int *slow,
                      record **all, int *nall, int *cap, char *notes, size_t nnotes) {
  int fds[2];
  if (pipe(fds)) return;
  fflush(stdout);
  fflush(stderr);
  pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    alarm((unsigned)limit);
    int rc = run_case(topo, n, cli, reps, slow, max_ny, fds[1]);
    close(fds[1]);
    _exit(rc);
  }
  close(fds[1]);
  if (pid < 0) {
    close(fds[0]);
    return;
  }
  record r;
  int got_case = 0;
  for (;;) {
    size_t got = 0;
    while (got < sizeof r) {
      ssize_t k = read(fds[0], (char *)&r + got, sizeof r - got);
      if (k < 0 && errno == EINTR) continue;
      if (k <= 0) break;
      got += (size_t)k;
    }
    if (got < sizeof r) break;
    if (*nall == *cap) {
      *cap = *cap ? 2 * *cap : 64;
      *all = realloc(*all, sizeof(record) * (size_t)*cap);
    }
    (*all)[(*nall)++] = r;
    got_case++;
  }
  /* too slow here: skip at the next size */
  double best = 0;
  for (int i = *nall - got_case; i < *nall; i++)
    if (!(*all)[i].status && (best == 0 || (*all)[i].factor_s < best)) best = (*all)[i].factor_s;
  for (int i = *nall - got_case; i < *nall; i++) {
    const record *q = &(*all)[i];
    for (int k = 0; k < NCONFIG; k++)
      if (configs[k][0] == q->ordering && configs[k][1] == q->body && (q->body || configs[k][2] == q->btf))
        slow[k] = q->status != 0 || q->factor_s > SLOW_RATIO * best || q->factor_s > SLOW_FACTOR_S;
  }
  close(fds[0]);
  int st = 0;
  waitpid(pid, &st, 0);
  char why[256] = "";
  if (WIFSIGNALED(st))
    snprintf(why, sizeof why, "%s", WTERMSIG(st) == SIGALRM ? "time limit" : strsignal(WTERMSIG(st)));
  else if (WIFEXITED(st) && WEXITSTATUS(st) == 3)
    snprintf(why, sizeof why, "more unknowns than --max-ny %lld: memory", max_ny);
  else if (WIFEXITED(st) && WEXITSTATUS(st))
    snprintf(why, sizeof why, "could not build the model (see stderr)");
  if (why[0]) {
    size_t len = strlen(notes);
    if (got_case)
      snprintf(notes + len, nnotes - len, "- %s n=%ld: stopped (%s, limit %d s) after %d of %d configurations.\n",
               topo, n, why, limit, got_case, NCONFIG);
    else
      snprintf(notes + len, nnotes - len, "- %s n=%ld: not measured (%s).\n", topo, n, why);
    printf("bench=ordering case=%s n=%ld skipped=%s\n", topo, n,
           WIFSIGNALED(st) ? "limit" : WEXITSTATUS(st) == 3 ? "max_ny" : "model");
    fflush(stdout);
  }
}

/* Records (and case notes) back from the bench= lines of an earlier run. */
static int read_log(const char *path, record **all, int *nall, int *cap, char *notes, size_t nnotes) {
  FILE *f = fopen(path, "r");
  if (!f) return -1;
  char line[2048];
  while (fgets(line, sizeof line, f)) {
    if (strncmp(line, "bench=ordering ", 15)) continue;
    record r;
    memset(&r, 0, sizeof r);
    char skipped[64] = "";
    int have_ordering = 0;
    for (char *tok = strtok(line + 15, " \n"); tok; tok = strtok(NULL, " \n")) {
      char *eq = strchr(tok, '=');
      if (!eq) continue;
      *eq = 0;
      const char *k = tok, *v = eq + 1;
      if (!strcmp(k, "case")) snprintf(r.topo, sizeof r.topo, "%s", v);
      else if (!strcmp(k, "n")) r.n = atol(v);
      else if (!strcmp(k, "ordering")) r.ordering = ks_ordering_parse(v), have_ordering = 1;
      else if (!strcmp(k, "level")) r.body = !strcmp(v, "body");
      else if (!strcmp(k, "btf")) r.btf = atoi(v);
      else if (!strcmp(k, "ny")) r.ny = atoll(v);
      else if (!strcmp(k, "nnz")) r.nnz = atoll(v);
      else if (!strcmp(k, "analyze_s")) r.analyze_s = atof(v);
      else if (!strcmp(k, "factor_s")) r.factor_s = atof(v);
      else if (!strcmp(k, "refactor_s")) r.refactor_s = atof(v);
      else if (!strcmp(k, "solve_s")) r.solve_s = atof(v);
      else if (!strcmp(k, "refactor_min_s")) r.refactor_min_s = atof(v);
      else if (!strcmp(k, "factor_wall_s")) r.factor_wall_s = atof(v);
      else if (!strcmp(k, "refactor_wall_s")) r.refactor_wall_s = atof(v);
      else if (!strcmp(k, "lu_nnz")) r.lu_nnz = atoll(v);
      else if (!strcmp(k, "offdiag_pivots")) r.noffdiag = atol(v);
      else if (!strcmp(k, "blocks")) r.nblocks = atol(v);
      else if (!strcmp(k, "resid")) r.resid = atof(v);
      else if (!strcmp(k, "skipped")) snprintf(skipped, sizeof skipped, "%s", v);
    }
    if (!have_ordering) { /* the whole case */
      size_t len = strlen(notes);
      snprintf(notes + len, nnotes - len, "- %s n=%ld: not measured (%s).\n", r.topo, r.n,
               !strcmp(skipped, "max_ny")  ? "more unknowns than --max-ny: memory"
               : !strcmp(skipped, "limit") ? "time limit"
                                           : "could not build the model");
      continue;
    }
    r.status = !skipped[0] ? 0 : !strcmp(skipped, "fill_over_32_nnz") ? 1 : !strcmp(skipped, "klu_failed") ? 2 : 3;
    if (*nall == *cap) {
      *cap = *cap ? 2 * *cap : 64;
      *all = realloc(*all, sizeof(record) * (size_t)*cap);
    }
    (*all)[(*nall)++] = r;
  }
  fclose(f);
  return 0;
}

/* Parse "100,1000" into sizes; returns the count. */
static int parse_sizes(const char *s, long *out, int max) {
  int k = 0;
  while (*s && k < max) {
    char *end;
    long v = strtol(s, &end, 10);
    if (end == s || v < 1) return -1;
    out[k++] = v;
    s = *end == ',' ? end + 1 : end;
    if (*end && *end != ',') return -1;
  }
  return k;
}

/* What AUTO resolves to on a small scene of this topology. */
static const char *auto_name(const char *topo) {
  ks_scene *s = NULL;
  ks_model *m = NULL;
  ks_error err = {0};
  const char *name = "?";
  if (!load_case(topo, 3, cli_path, &s, &err) && !ks_model_compile(s, &m, &err))
    name = ks_ordering_name(ks_ordering_resolve_model(KS_ORDER_AUTO, m));
  ks_model_free(&m);
  ks_scene_free(&s);
  return name;
}

/* "metis body", "amd pattern btf=1", ... */
static void config_label(char *buf, size_t n, int ordering, int body, int btf) {
  if (body) snprintf(buf, n, "%s body", ks_ordering_name(ordering));
  else snprintf(buf, n, "%s pattern btf=%d", ks_ordering_name(ordering), btf);
}

/* The columns of the summary: refactor time over the fastest. */
static const int summary_cols[][3] = {{KS_ORDER_METIS, 1, 0},  {KS_ORDER_AMD, 1, 0},   {KS_ORDER_NATURAL, 1, 0},
                                      {KS_ORDER_COLAMD, 0, 1}, {KS_ORDER_METIS, 0, 1}, {KS_ORDER_AMD, 0, 1}};
#define NSUMMARY ((int)(sizeof summary_cols / sizeof summary_cols[0]))

/* The markdown table and the fastest configuration of each case. */
static void write_table(const char *path, const record *all, int nall, int reps, const char *notes) {
  FILE *f = fopen(path, "w");
  if (!f) {
    fprintf(stderr, "bench_ordering: cannot write %s\n", path);
    return;
  }
  char label[64];
  fprintf(f, "# KLU orderings on the Newton matrix\n\n");
  fprintf(f, "`build/bench/bench_ordering --table bench/results/ordering.md` (bench/bench_ordering.c). "
             "Maximal-coordinate Newton matrix of the scene at its initial state (cj = 100; its λ, μ "
             "diagonals are zero), factored with klu_l. *pattern*: the ordering of the matrix pattern "
             "(METIS_NodeND on A + Aᵀ through KLU's user-ordering hook, KLU's own AMD and COLAMD), BTF on "
             "or off; *body*: the bodies ordered (METIS, AMD on the graph of bodies and joints, natural = "
             "breadth-first from the ground) and each joint's rows placed after its later body, handed to "
             "KLU as a given order (BTF off). Times: CPU seconds of the factoring thread (KLU runs on one; "
             "other work on the machine disturbs CPU time less than wall time), medians of %d repeats "
             "(analysis: %d, refactorisation: twice as many, alternating two value sets; its fastest is "
             "*refactor min*, its wall-clock median *refactor wall*); fewer repeats for factorisations over "
             "1 s (3) or 5 s (1). refactor = klu_l_refactor, what the integrator pays at almost every "
             "setup; "
             "lu_nnz = entries of L + U (+ off-diagonal BTF blocks), L's unit diagonal not counted; fill = "
             "lu_nnz / nnz(A); off-diagonal pivots: columns where partial pivoting rejected the diagonal. "
             "A configuration whose factorisation took over %.0f times the fastest's (or %.0f s) is not run at "
             "the next size. Measured on this 2-core machine while other work ran on it: compare within a "
             "case.\n\n",
             reps, reps < 3 ? reps : 3, SLOW_RATIO, SLOW_FACTOR_S);
  fprintf(f, "| case | N | ny | nnz(A) | ordering | analyze_s | factor_s | refactor_s | refactor min | solve_s | "
             "refactor wall | lu_nnz | fill | off-diag pivots |\n");
  fprintf(f, "|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (int i = 0; i < nall; i++) {
    const record *r = &all[i];
    config_label(label, sizeof label, r->ordering, r->body, r->btf);
    if (r->status == 0)
      fprintf(f, "| %s | %ld | %lld | %lld | %s | %.4g | %.4g | %.4g | %.4g | %.4g | %.4g | %lld | %.2f | %ld |\n",
              r->topo, r->n, r->ny, r->nnz, label, r->analyze_s, r->factor_s, r->refactor_s, r->refactor_min_s,
              r->solve_s, r->refactor_wall_s, r->lu_nnz, (double)r->lu_nnz / (double)r->nnz, r->noffdiag);
    else
      fprintf(f, "| %s | %ld | %lld | %lld | %s | %s | | | | | | | | |\n", r->topo, r->n, r->ny, r->nnz, label,
              r->status == 1   ? "not run: fill > 32 nnz(A)"
              : r->status == 3 ? "not run: too slow at the smaller N"
                               : "KLU failed");
  }
  fprintf(f, "\n## Fastest per case\n\n");
  fprintf(f, "The fastest configuration by refactor_s and by factor_s, and each one's refactor_s over the "
             "fastest (– not run).\n\n| case | N | fastest refactor | fastest factor |");
  for (int c = 0; c < NSUMMARY; c++) {
    config_label(label, sizeof label, summary_cols[c][0], summary_cols[c][1], summary_cols[c][2]);
    fprintf(f, " %s |", label);
  }
  fprintf(f, "\n|---|---:|---|---|");
  for (int c = 0; c < NSUMMARY; c++) fprintf(f, "---:|");
  fprintf(f, "\n");
  for (int i = 0; i < nall;) {
    int j = i;
    while (j < nall && !strcmp(all[j].topo, all[i].topo) && all[j].n == all[i].n) j++;
    int best = -1, bestf = -1;
    for (int k = i; k < j; k++) {
      if (all[k].status) continue;
      if (best < 0 || all[k].refactor_s < all[best].refactor_s) best = k;
      if (bestf < 0 || all[k].factor_s < all[bestf].factor_s) bestf = k;
    }
    if (best >= 0) {
      config_label(label, sizeof label, all[best].ordering, all[best].body, all[best].btf);
      fprintf(f, "| %s | %ld | %s | ", all[i].topo, all[i].n, label);
      config_label(label, sizeof label, all[bestf].ordering, all[bestf].body, all[bestf].btf);
      fprintf(f, "%s |", label);
      for (int c = 0; c < NSUMMARY; c++) {
        double ratio = 0;
        for (int k = i; k < j; k++)
          if (!all[k].status && all[k].ordering == summary_cols[c][0] && all[k].body == summary_cols[c][1] &&
              (all[k].body || all[k].btf == summary_cols[c][2]))
            ratio = all[k].refactor_s / all[best].refactor_s;
        if (ratio > 0) fprintf(f, " %.2f |", ratio);
        else fprintf(f, " – |");
      }
      fprintf(f, "\n");
    }
    i = j;
  }
  fprintf(f, "\n## Default per topology\n\n");
  for (int i = 0; i < nall; i++) {
    if (i > 0 && !strcmp(all[i].topo, all[i - 1].topo)) continue;
    int wins[NCONFIG] = {0}, ncase = 0, bestcfg = -1;
    long nmax = 0;
    for (int a = i; a < nall && !strcmp(all[a].topo, all[i].topo);) {
      int b = a, best = -1;
      while (b < nall && !strcmp(all[b].topo, all[a].topo) && all[b].n == all[a].n) {
        if (!all[b].status && (best < 0 || all[b].refactor_s < all[best].refactor_s)) best = b;
        b++;
      }
      if (best >= 0) {
        for (int k = 0; k < NCONFIG; k++)
          if (configs[k][0] == all[best].ordering && configs[k][1] == all[best].body &&
              (all[best].body || configs[k][2] == all[best].btf))
            wins[k]++, bestcfg = all[a].n >= nmax ? k : bestcfg;
        ncase++;
        if (all[a].n > nmax) nmax = all[a].n;
      }
      a = b;
    }
    fprintf(f, "- %s: fastest refactorisation", all[i].topo);
    for (int k = 0; k < NCONFIG; k++)
      if (wins[k]) {
        config_label(label, sizeof label, configs[k][0], configs[k][1], configs[k][2]);
        fprintf(f, " %s in %d of %d sizes;", label, wins[k], ncase);
      }
    if (bestcfg >= 0) {
      config_label(label, sizeof label, configs[bestcfg][0], configs[bestcfg][1], configs[bestcfg][2]);
      fprintf(f, " at N = %ld: %s.", nmax, label);
    }
    fprintf(f, " `auto` for this topology (ks_ordering_resolve_model): %s.\n", auto_name(all[i].topo));
  }
  if (notes[0]) fprintf(f, "\n## Not measured\n\n%s", notes);
  fclose(f);
  printf("table written to %s\n", path);
}

int main(int argc, char **argv) {
  long sizes[16] = {100, 1000, 10000, 100000}, lsizes[16] = {100, 1000, 10000, 100000};
  int nsizes = 4, nlsizes = 4, reps = 5, limit = 2400;
  long long max_ny = 3000000;
  const char *cli = KS_CLI_PATH, *table = NULL, *from_log = NULL;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--sizes") && i + 1 < argc) nsizes = parse_sizes(argv[++i], sizes, 16);
    else if (!strcmp(argv[i], "--ladder-sizes") && i + 1 < argc) nlsizes = parse_sizes(argv[++i], lsizes, 16);
    else if (!strcmp(argv[i], "--reps") && i + 1 < argc) reps = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--limit") && i + 1 < argc) limit = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--cli") && i + 1 < argc) cli = argv[++i];
    else if (!strcmp(argv[i], "--max-ny") && i + 1 < argc) max_ny = atoll(argv[++i]);
    else if (!strcmp(argv[i], "--table") && i + 1 < argc) table = argv[++i];
    else if (!strcmp(argv[i], "--from-log") && i + 1 < argc) from_log = argv[++i];
    else {
      fprintf(stderr, "usage: bench_ordering [--sizes LIST] [--ladder-sizes LIST] [--reps R] [--limit S] "
                      "[--max-ny M] [--cli KANESIM] [--table FILE.md] [--from-log FILE]\n");
      return 2;
    }
  }
  if (nsizes < 0 || nlsizes < 0 || reps < 1 || limit < 1) {
    fprintf(stderr, "bench_ordering: bad --sizes, --ladder-sizes, --reps or --limit\n");
    return 2;
  }
  cli_path = cli;
  record *all = NULL;
  int nall = 0, cap = 0;
  char notes[4096] = "";
  if (from_log) { /* the table again from an earlier run's output */
    if (read_log(from_log, &all, &nall, &cap, notes, sizeof notes)) {
      fprintf(stderr, "bench_ordering: cannot read %s\n", from_log);
      return 1;
    }
    if (table) write_table(table, all, nall, reps, notes);
    free(all);
    return 0;
  }
  int slow[NCONFIG] = {0};
  for (int k = 0; k < nsizes; k++)
    fork_case("chain", sizes[k], cli, reps, limit, max_ny, slow, &all, &nall, &cap, notes, sizeof notes);
  memset(slow, 0, sizeof slow);
  for (int k = 0; k < nlsizes; k++)
    fork_case("ladder", lsizes[k], cli, reps, limit, max_ny, slow, &all, &nall, &cap, notes, sizeof notes);
  if (table) write_table(table, all, nall, reps, notes);
  free(all);
  return 0;
}
