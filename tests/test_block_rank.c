/* Large loop blocks are decided by sparse QR (SuiteSparseQR, block_rank.c),
 * small ones by the dense PUTD; SPQR's rank detection is a heuristic, so on
 * blocks both can do the two must find the same dependent rows. Ladders and
 * rows of four-bars from the generators, and the rhombic linkage.
 *
 *   test_block_rank SCENE_DIR */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

/* Compile text with the dense or the sparse path forced; NULL on failure. */
static ks_model *compile_with(const char *text, int sparse, ks_scene **s) {
  setenv("KS_RANK_DENSE_LIMIT", sparse ? "0" : "1e18", 1);
  ks_error err = {0};
  ks_model *m = NULL;
  if (ks_scene_load_string(text, "<block>", s, &err) || ks_model_compile(*s, &m, &err)) {
    CHECK(0, "%s", err.text);
    return NULL;
  }
  return m;
}

/* The same active rows, ranks and mobility from both paths. */
static void compare(const char *label, const char *text, int expect_redundant) {
  ks_scene *s1 = NULL, *s2 = NULL;
  ks_model *d = compile_with(text, 0, &s1), *sp = compile_with(text, 1, &s2);
  if (d && sp) {
    int same = d->nrow_active == sp->nrow_active;
    for (int r = 0; r < d->nrow && same; r++) same = (d->row_active[r] < 0) == (sp->row_active[r] < 0);
    CHECK(same, "%s: dense and sparse decide different rows (%d vs %d active)", label, d->nrow_active,
          sp->nrow_active);
    CHECK(d->nrow - d->nrow_active == expect_redundant, "%s: %d redundant rows, expected %d", label,
          d->nrow - d->nrow_active, expect_redundant);
    for (int k = 0; k < d->nblock; k++)
      CHECK(d->block_rank[k] == sp->block_rank[k], "%s: block %d rank %d vs %d", label, k, d->block_rank[k],
            sp->block_rank[k]);
    printf("%s: %d rows, %d redundant, dof %d: dense and sparse agree\n", label, d->nrow,
           d->nrow - d->nrow_active, d->ndof);
  }
  ks_model_free(&d);
  ks_model_free(&sp);
  ks_scene_free(&s1);
  ks_scene_free(&s2);
  unsetenv("KS_RANK_DENSE_LIMIT");
}

/* A generator's scene as text (caller frees). */
static char *gen(int (*write)(FILE *, long), long n) {
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  write(f, n);
  fclose(f);
  return buf;
}

int main(int argc, char **argv) {
  if (argc != 2) return 2;
  char path[4096];
  snprintf(path, sizeof path, "%s/rhombic_linkage.json", argv[1]);
  char *t = tu_slurp(path);
  if (t) compare("rhombic linkage", t, 3);
  free(t);
  for (long n = 1; n <= 12; n += 11) {
    char label[64];
    t = gen(ks_gen_ladder_write, n);
    snprintf(label, sizeof label, "ladder %ld", n);
    compare(label, t, 3 * (int)n);
    free(t);
    t = gen(ks_gen_fourbars_write, n);
    snprintf(label, sizeof label, "fourbars %ld", n);
    compare(label, t, 3 * (int)n);
    free(t);
  }
  return tu_result("block_rank");
}
