/* kanesim putd: the pseudo-uptriangular decomposition of a constraint matrix
 * given on the command line, printed as JSON arrays one per line. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_opts.h"
#include "commands.h"
#include "kanesim/putd.h"

/* Fixed-point format of every printed entry (tests compare to 4 decimals). */
#define KS_PUTD_FMT "%.10f"

/* Print one number, with -0 printed as 0. */
static void ks_print_number(double v) {
  if (fabs(v) < 5e-11) v = 0.0;
  printf(KS_PUTD_FMT, v);
}

/* Print "name = [[..],..]" for a rows x cols matrix stored column-major with leading dim ld. */
static void ks_print_matrix(const char *name, const double *a, int rows, int cols, int ld) {
  printf("%s = [", name);
  for (int i = 0; i < rows; i++) {
    putchar('[');
    for (int j = 0; j < cols; j++) {
      if (j) putchar(',');
      ks_print_number(a[(size_t)j * (size_t)ld + i]);
    }
    putchar(']');
    if (i + 1 < rows) putchar(',');
  }
  puts("]");
}

/* Skip spaces and tabs. */
static const char *ks_skip_blank(const char *s) {
  while (*s == ' ' || *s == '\t') s++;
  return s;
}

/* Parse "a,b,c;d,e,f" into a newly allocated row-major m x n array. Returns 0 or 1 (error printed). */
static int ks_parse_matrix(const char *text, double **out, int *m_out, int *n_out) {
  size_t cap = 1;
  for (const char *p = text; *p; p++)
    if (*p == ',' || *p == ';') cap++;
  double *v = malloc(sizeof(double) * cap);
  if (!v) return ks_cli_error("putd: out of memory");
  int m = 0, n = -1, col = 0;
  size_t cnt = 0;
  const char *p = text;
  for (;;) {
    p = ks_skip_blank(p);
    char *end = NULL;
    errno = 0;
    double x = strtod(p, &end);
    if (end == p) {
      free(v);
      return ks_cli_error("putd: --matrix: expected a number at row %d, column %d, near \"%.20s\"",
                          m + 1, col + 1, p);
    }
    if (!isfinite(x) || errno == ERANGE) {
      free(v);
      return ks_cli_error("putd: --matrix: entry at row %d, column %d is not a finite number",
                          m + 1, col + 1);
    }
    v[cnt++] = x;
    col++;
    p = ks_skip_blank(end);
    if (*p == ',') {
      p++;
      continue;
    }
    if (*p == ';' || *p == '\0') {
      if (n < 0) n = col;
      else if (col != n) {
        free(v);
        return ks_cli_error("putd: --matrix: row %d has %d entries, row 1 has %d (ragged rows)",
                            m + 1, col, n);
      }
      m++;
      col = 0;
      if (*p == '\0') break;
      p++;
      continue;
    }
    free(v);
    return ks_cli_error("putd: --matrix: unexpected character '%c' at row %d, column %d", *p,
                        m + 1, col);
  }
  *out = v;
  *m_out = m;
  *n_out = n;
  return 0;
}

static const char putd_usage[] =
    "usage: kanesim putd --matrix \"a,b,c;d,e,f\" [--variant seed|stable] [--pivot none|norm|ordered] [--tol X]\n"
    "The pseudo-uptriangular decomposition of the m x n constraint matrix B (rows split by ';'):\n"
    "prints H1.. (n x n, one per rank), R (m x m), rank, perm (when pivoted) and the\n"
    "complement H^T D2 (n x (n - r)) as JSON arrays, one per line. Every option also as --opt=value.\n"
    "  --matrix B          the matrix\n"
    "  --variant V         seed (the paper's reflections) | stable (default: no cancellation)\n"
    "  --pivot P           none (default) | norm | ordered: row pivoting (needed when m > n)\n"
    "  --tol X             rank tolerance in [0, 1) (0 = default)\n"
    "  -h, --help          this text;  -V, --version  the version\n";

enum { OPT_MATRIX = 256, OPT_VARIANT, OPT_PIVOT, OPT_TOL };

static const struct option putd_long[] = {
    {"matrix", required_argument, NULL, OPT_MATRIX}, {"variant", required_argument, NULL, OPT_VARIANT},
    {"pivot", required_argument, NULL, OPT_PIVOT},   {"tol", required_argument, NULL, OPT_TOL},
    {"help", no_argument, NULL, 'h'},                {"version", no_argument, NULL, 'V'},
    {NULL, 0, NULL, 0}};

/* kanesim putd --matrix "a,b;c,d" [--variant seed|stable] [--pivot none|norm|ordered] [--tol X] */
int ks_cmd_putd(int argc, char **argv) {
  const char *matrix = NULL;
  ks_putd_options opt = {KS_PUTD_STABLE, KS_PUTD_PIVOT_NONE, 0.0};
  const ks_optspec spec = {"putd", putd_long, "hV", 0};
  if (ks_opt_prescan(&spec, argc, argv)) return 1;
  int started = 0, c;
  while ((c = ks_opt_next(&spec, argc, argv, &started)) != -1) {
    const char *v = optarg;
    switch (c) {
    case 'h': fputs(putd_usage, stdout); return 0;
    case 'V': ks_cli_print_version(); return 0;
    case OPT_MATRIX: matrix = v; break;
    case OPT_VARIANT:
      if (!strcmp(v, "seed")) opt.variant = KS_PUTD_SEED;
      else if (!strcmp(v, "stable")) opt.variant = KS_PUTD_STABLE;
      else return ks_cli_error("putd: --variant must be seed or stable");
      break;
    case OPT_PIVOT:
      if (!strcmp(v, "none")) opt.pivot = KS_PUTD_PIVOT_NONE;
      else if (!strcmp(v, "norm")) opt.pivot = KS_PUTD_PIVOT_NORM;
      else if (!strcmp(v, "ordered")) opt.pivot = KS_PUTD_PIVOT_ORDERED;
      else return ks_cli_error("putd: --pivot must be none, norm or ordered");
      break;
    case OPT_TOL: {
      char *end = NULL;
      double t = strtod(v, &end);
      if (end == v || *ks_skip_blank(end) != '\0' || !isfinite(t) || t < 0.0 || t >= 1.0)
        return ks_cli_error("putd: --tol must be a number in [0, 1) (0 = default)");
      opt.rank_tol = t;
      break;
    }
    case 1: return ks_cli_error("putd: unexpected argument '%s' (the matrix goes after --matrix)", v);
    default: return 1; /* its line is printed */
    }
  }
  if (optind < argc) return ks_cli_error("putd: unexpected argument '%s' (the matrix goes after --matrix)", argv[optind]);
  if (!matrix) return ks_cli_error("putd: --matrix \"a,b,c;d,e,f\" is required");

  double *B = NULL;
  int m = 0, n = 0;
  if (ks_parse_matrix(matrix, &B, &m, &n)) return 1;
  if (m > n && opt.pivot == KS_PUTD_PIVOT_NONE) {
    free(B);
    return ks_cli_error("putd: B is %d x %d with more rows than columns; use --pivot norm or "
                        "--pivot ordered (then rank <= %d)",
                        m, n, n);
  }

  /* B row-major (m x n) is A = Bᵀ column-major with lda = n. */
  size_t nw = ks_putd_workspace(n, m), niw = ks_putd_iworkspace(n, m);
  double *work = malloc(sizeof(double) * (nw ? nw : 1));
  int *iwork = malloc(sizeof(int) * (niw ? niw : 1));
  size_t nn = (size_t)n;
  double *buf = malloc(sizeof(double) * (nn * nn + (size_t)m * (size_t)m + 1));
  if (!work || !iwork || !buf) {
    free(B), free(work), free(iwork), free(buf);
    return ks_cli_error("putd: out of memory");
  }
  ks_putd f;
  int st = ks_putd_factor(&f, n, m, B, n, &opt, work, iwork);
  if (st != 0) {
    free(B), free(work), free(iwork), free(buf);
    return ks_cli_error("putd: factorisation failed (status %d)", st);
  }
  int r = f.rank;
  char name[32];
  for (int q = 1; q <= r; q++) {
    ks_putd_reflection(&f, q, buf);
    snprintf(name, sizeof name, "H%d", q);
    ks_print_matrix(name, buf, n, n, n);
  }
  /* R = the m x m upper part of H A P: [R11 R12; 0 0], zero-padded past the rank. */
  double *R = buf + nn * nn;
  for (int j = 0; j < m; j++)
    for (int i = 0; i < m; i++)
      R[(size_t)j * (size_t)m + i] = (i < r && i <= j) ? f.qr[(size_t)j * nn + i] : 0.0;
  ks_print_matrix("R", R, m, m, m);
  printf("rank = %d\n", r);
  int identity = 1;
  for (int k = 0; k < m; k++)
    if (f.perm[k] != k) identity = 0;
  if (opt.pivot != KS_PUTD_PIVOT_NONE || !identity) {
    printf("perm = [");
    for (int k = 0; k < m; k++) printf(k ? ",%d" : "%d", f.perm[k]);
    puts("]");
  }
  ks_putd_complement(&f, buf, n);
  ks_print_matrix("complement", buf, n, n - r, n);
  free(B), free(work), free(iwork), free(buf);
  return 0;
}
