/* The elimination width of a spanning tree (model/tree_width.c,
 * ks_model.tree_width) and the tree model/topology.c chooses by it. Two
 * algorithms check each other: the width by the definition, literally (live
 * sets as lists, merged regions relabelled on every merge: O(nbody^2)),
 * against ks_tree_width's O(n log n) sweep; and the trees against references
 * built here from their description (breadth first from the ground over the
 * joints in index order, distance links never in the tree; the candidate's
 * ground expands one edge, the next only when the queue runs dry; then the
 * floating roots in body order). Widths count rows (joint_nrow: revolute 5,
 * universal 4, spherical 3), so gen ladder 3's breadth-first tree (three
 * revolute heads open at once: 15 rows) is over the 8-row threshold already.
 *
 *   test_tree_width CASE [APP_SCENE_DIR TEST_SCENE_DIR]
 *
 * generated  gen ladder 20 and 3 take the comb (lower rail from the ground,
 *            rung k on lower k, upper k on rung k): cut exactly upin1..N,
 *            width 10 (two revolute closures), where breadth first cuts
 *            head1..N, width 5N; ropeladder 20 likewise (cut rball1..20,
 *            width 6 against 60); fourbars 20 keeps breadth first (cut
 *            exactly right1..20, width 10; the one-ground-edge tree's is
 *            larger); ropeladder and fourbars 1000 the same at scale.
 * threshold  a two-rung ladder with universal heads and spherical upper pins:
 *            breadth first (width 8 rows, the most it is kept at) stays
 *            although the comb's is 6; with revolute heads (width 10) the
 *            comb (6) is taken.
 * random     2000 random multigraphs (up to 30 bodies, 70 joints of 1..6 rows,
 *            some distance links, some bodies unattached: floating roots),
 *            model arrays only: both widths agree on both reference trees.
 * scenes     every JSON scene of apps/scenes and tests/scenes (not bad/):
 *            today's tree exactly (the breadth-first reference, every array),
 *            tree_width the literal width; where it exceeds 8 rows (Andrews'
 *            squeezer: 15), the candidate is no smaller (why it was kept). */
#include <dirent.h>
#include <sys/stat.h>

#include "testutil.h"

#include "model/tree_width.h"

/* A spanning forest, as the model stores one. */
typedef struct {
  int *parent;   /* (nbody) body_tree_parent */
  int *joint;    /* (nbody) body_tree_joint */
  int *order;    /* (nbody) tree_order */
  int *in_tree;  /* (njoint) */
  int *reversed; /* (njoint) */
  int ntree;
} tree;

/* Allocate a tree for m. */
static void tree_alloc(tree *t, const ks_model *m) {
  t->parent = calloc((size_t)m->nbody + 1, sizeof(int));
  t->joint = calloc((size_t)m->nbody + 1, sizeof(int));
  t->order = calloc((size_t)m->nbody + 1, sizeof(int));
  t->in_tree = calloc((size_t)m->njoint + 1, sizeof(int));
  t->reversed = calloc((size_t)m->njoint + 1, sizeof(int));
  if (!t->parent || !t->joint || !t->order || !t->in_tree || !t->reversed) abort();
}

/* Free a tree. */
static void tree_free(tree *t) {
  free(t->parent); free(t->joint); free(t->order); free(t->in_tree); free(t->reversed);
}

/* The model's own tree (views, not copies). */
static tree model_tree(const ks_model *m) {
  tree t = {m->body_tree_parent, m->body_tree_joint, m->tree_order, m->joint_in_tree, m->joint_reversed, m->ntree};
  return t;
}

/* The other end of joint j from vertex v (vertex 0 the ground, b+1 body b), or -1 when j does not touch v. */
static int other_end(const ks_model *m, int j, int v) {
  int a = m->joint_parent[j] + 1, b = m->joint_child[j] + 1;
  return a == v ? b : b == v ? a : -1;
}

/* Put w in the tree from v over joint j. */
static void hang(const ks_model *m, tree *t, int *queue, int *tail, char *seen, int v, int w, int j, int *norder,
                 int from_ground) {
  seen[w] = 1;
  queue[(*tail)++] = w;
  t->in_tree[j] = 1;
  t->reversed[j] = m->joint_child[j] + 1 == v;
  t->joint[w - 1] = j;
  t->parent[w - 1] = v - 1;
  t->order[(*norder)++] = w - 1;
  t->ntree += from_ground;
}

/* The lowest-index ground joint to a body not seen (not a distance link), or -1. */
static int next_ground_joint(const ks_model *m, const char *seen) {
  for (int j = 0; j < m->njoint; j++) {
    int w = other_end(m, j, 0);
    if (w > 0 && !seen[w] && m->joint_type[j] != KS_JOINT_DISTANCE) return j;
  }
  return -1;
}

/* The reference tree from its description: breadth first from the ground
 * (ground_all: the ground's joints all at once; else one, the next when the
 * queue runs dry), joints in index order, then each body not reached. */
static void tree_reference(const ks_model *m, int ground_all, tree *t) {
  int nv = m->nbody + 1, norder = 0;
  int *queue = malloc(sizeof(int) * (size_t)nv);
  char *seen = calloc((size_t)nv, 1);
  if (!queue || !seen) abort();
  for (int b = 0; b < m->nbody; b++) t->parent[b] = -2, t->joint[b] = -1;
  for (int j = 0; j < m->njoint; j++) t->in_tree[j] = t->reversed[j] = 0;
  t->ntree = 0;
  for (int root = 0; root < nv; root++) {
    if (seen[root]) continue;
    int head = 0, tail = 0;
    seen[root] = 1;
    queue[tail++] = root;
    if (root > 0) t->order[norder++] = root - 1;
    for (;;) {
      if (head == tail) {
        int j = root == 0 && !ground_all ? next_ground_joint(m, seen) : -1;
        if (j < 0) break;
        hang(m, t, queue, &tail, seen, 0, other_end(m, j, 0), j, &norder, 1);
        continue;
      }
      int v = queue[head++];
      if (v == 0 && !ground_all) {
        int j = next_ground_joint(m, seen);
        if (j >= 0) hang(m, t, queue, &tail, seen, 0, other_end(m, j, 0), j, &norder, 1);
        continue;
      }
      for (int j = 0; j < m->njoint; j++) {
        int w = other_end(m, j, v);
        if (w >= 0 && !seen[w] && m->joint_type[j] != KS_JOINT_DISTANCE)
          hang(m, t, queue, &tail, seen, v, w, j, &norder, root == 0);
      }
    }
  }
  free(queue);
  free(seen);
}

/* Rows of the closures in list. */
static int rows_of(const ks_model *m, const int *list, int n) {
  int w = 0;
  for (int k = 0; k < n; k++) w += m->joint_nrow[list[k]];
  return w;
}

/* The width of t by the definition, literally: bodies from the leaves to the
 * root (reverse order), then the virtual root (the ground) with the tree roots
 * as children; at a node the live list starts with the closures ending there,
 * each child in order adds its frontier, then the closures whose two ends lie
 * in the merged region (labels top[] relabelled at each merge) leave. */
static int width_literal(const ks_model *m, const tree *t) {
  int nb = m->nbody, nj = m->njoint, width = 0;
  int *top = malloc(sizeof(int) * ((size_t)nb + 1)), *stamp = malloc(sizeof(int) * ((size_t)nj + 1));
  int *live = malloc(sizeof(int) * ((size_t)nj + 1)), *nfront = calloc((size_t)nb + 1, sizeof(int));
  int **front = calloc((size_t)nb + 1, sizeof(int *));
  if (!top || !stamp || !live || !nfront || !front) abort();
  for (int v = 0; v <= nb; v++) top[v] = v;
  for (int j = 0; j < nj; j++) stamp[j] = -1;
  for (int k = nb - 1; k >= -1; k--) {
    int i = k < 0 ? 0 : t->order[k] + 1, nlive = 0;
    for (int j = 0; j < nj; j++)
      if (!t->in_tree[j] && other_end(m, j, i) >= 0) live[nlive++] = j, stamp[j] = i;
    if (rows_of(m, live, nlive) > width) width = rows_of(m, live, nlive);
    for (int o = 0; o < nb; o++) {
      int c = t->order[o] + 1, pc = t->parent[c - 1] >= 0 ? t->parent[c - 1] + 1 : 0;
      if (pc != i || c == i) continue;
      for (int f = 0; f < nfront[c]; f++)
        if (stamp[front[c][f]] != i) live[nlive++] = front[c][f], stamp[front[c][f]] = i;
      if (rows_of(m, live, nlive) > width) width = rows_of(m, live, nlive);
      for (int x = 0; x <= nb; x++)
        if (top[x] == c) top[x] = i;
      int kept = 0;
      for (int f = 0; f < nlive; f++) {
        int j = live[f];
        if (!(top[m->joint_parent[j] + 1] == i && top[m->joint_child[j] + 1] == i)) live[kept++] = j;
      }
      nlive = kept;
      free(front[c]);
      front[c] = NULL;
    }
    front[i] = malloc(sizeof(int) * ((size_t)nlive + 1));
    if (!front[i]) abort();
    memcpy(front[i], live, sizeof(int) * (size_t)nlive);
    nfront[i] = nlive;
  }
  for (int v = 0; v <= nb; v++) free(front[v]);
  free(front); free(nfront); free(live); free(stamp); free(top);
  return width;
}

/* ks_tree_width of tree t, put into a copy of m's tree arrays for the call. */
static int width_fast(ks_model *m, const tree *t) {
  tree keep;
  tree_alloc(&keep, m);
  tree mine = model_tree(m);
  size_t nb = sizeof(int) * (size_t)m->nbody, nj = sizeof(int) * (size_t)m->njoint;
  memcpy(keep.parent, mine.parent, nb); memcpy(keep.order, mine.order, nb); memcpy(keep.in_tree, mine.in_tree, nj);
  memcpy(mine.parent, t->parent, nb); memcpy(mine.order, t->order, nb); memcpy(mine.in_tree, t->in_tree, nj);
  int w = -1;
  CHECK(ks_tree_width(m, &w) == 0, "ks_tree_width failed");
  memcpy(mine.parent, keep.parent, nb); memcpy(mine.order, keep.order, nb); memcpy(mine.in_tree, keep.in_tree, nj);
  tree_free(&keep);
  return w;
}

/* 1 when the two trees are the same in every array. */
static int tree_equal(const ks_model *m, const tree *a, const tree *b) {
  size_t nb = sizeof(int) * (size_t)m->nbody, nj = sizeof(int) * (size_t)m->njoint;
  return a->ntree == b->ntree && !memcmp(a->parent, b->parent, nb) && !memcmp(a->joint, b->joint, nb) &&
         !memcmp(a->order, b->order, nb) && !memcmp(a->in_tree, b->in_tree, nj) &&
         !memcmp(a->reversed, b->reversed, nj);
}

/* 1 when name is prefix followed by digits only. */
static int named(const char *name, const char *prefix) {
  size_t n = strlen(prefix);
  if (strncmp(name, prefix, n) || !name[n]) return 0;
  for (const char *c = name + n; *c; c++)
    if (*c < '0' || *c > '9') return 0;
  return 1;
}

/* The cut set of t is exactly the joints named cut_prefix<k>. */
static void check_cut(const char *what, const ks_scene *sc, const ks_model *m, const tree *t, const char *cut_prefix) {
  int bad = 0, first = -1;
  for (int j = 0; j < m->njoint; j++)
    if (t->in_tree[j] == named(sc->joints[j].name, cut_prefix)) bad++, first = first < 0 ? j : first;
  CHECK(bad == 0, "%s: %d joints on the wrong side of the cut %s*, first %s (in tree %d)", what, bad, cut_prefix,
        first >= 0 ? sc->joints[first].name : "", first >= 0 ? t->in_tree[first] : 0);
}

/* For k = k0..n, the body named prefix<k> hangs in the model's tree from the body named parent_prefix<k + shift>. */
static void check_parent(const char *what, const ks_scene *sc, const ks_model *m, const char *prefix,
                         const char *parent_prefix, int shift, long k0, long n) {
  char name[64], pname[64];
  for (long k = k0; k <= n; k++) {
    snprintf(name, sizeof name, "%s%ld", prefix, k);
    snprintf(pname, sizeof pname, "%s%ld", parent_prefix, k + shift);
    int b = ks_scene_body_index(sc, name), p = ks_scene_body_index(sc, pname);
    CHECK(b >= 0 && p >= 0 && m->body_tree_parent[b] == p, "%s: %s hangs from %s, not %s", what, name,
          b >= 0 && m->body_tree_parent[b] >= 0 ? sc->bodies[m->body_tree_parent[b]].name : "ground/none", pname);
  }
}

/* The widths and trees of one compiled scene: the chosen one's (tree_width
 * against both algorithms), the breadth-first and the candidate reference
 * trees' (both algorithms agree); *chosen_is 0 breadth first, 1 the
 * candidate, -1 neither. */
static void widths(const char *what, ks_model *m, tree *bfs, tree *cand, int *w_bfs, int *w_cand, int *chosen_is) {
  tree_alloc(bfs, m);
  tree_alloc(cand, m);
  tree_reference(m, 1, bfs);
  tree_reference(m, 0, cand);
  tree mine = model_tree(m);
  int lit = width_literal(m, &mine);
  CHECK(m->tree_width == lit, "%s: tree_width %d, by the definition %d", what, m->tree_width, lit);
  *w_bfs = width_literal(m, bfs);
  *w_cand = width_literal(m, cand);
  int fb = width_fast(m, bfs), fc = width_fast(m, cand);
  CHECK(fb == *w_bfs && fc == *w_cand, "%s: ks_tree_width %d %d, by the definition %d %d (breadth first, candidate)",
        what, fb, fc, *w_bfs, *w_cand);
  *chosen_is = tree_equal(m, &mine, bfs) ? 0 : tree_equal(m, &mine, cand) ? 1 : -1;
}

/* A generated scene: the chosen tree is the reference expected (want_candidate), its cut
 * exactly cut_prefix*, its width want rows; the breadth-first width want_bfs. */
static void check_generated(const char *kind, long n, int want_candidate, const char *cut_prefix, int want,
                            int want_bfs, ks_scene **psc, ks_model **pm) {
  char what[64];
  snprintf(what, sizeof what, "%s %ld", kind, n);
  char *text = tu_gen_text(kind, n, 0);
  *psc = NULL;
  *pm = NULL;
  CHECK(text, "%s: no scene text", what);
  if (!text || tu_model_open(text, 0, psc, pm)) {
    free(text);
    return;
  }
  free(text);
  tree bfs, cand;
  int wb, wc, is;
  widths(what, *pm, &bfs, &cand, &wb, &wc, &is);
  tree mine = model_tree(*pm);
  CHECK(is == (want_candidate ? 1 : 0), "%s: the tree is %s, not the %s", what,
        is == 0 ? "breadth first" : is == 1 ? "the candidate" : "neither reference", want_candidate ? "candidate" : "breadth-first one");
  check_cut(what, *psc, *pm, &mine, cut_prefix);
  CHECK((*pm)->tree_width == want, "%s: width %d rows, want %d", what, (*pm)->tree_width, want);
  CHECK(wb == want_bfs, "%s: breadth-first width %d rows, want %d", what, wb, want_bfs);
  CHECK(want_candidate ? wc < wb : wc >= wb, "%s: candidate width %d against breadth first %d", what, wc, wb);
  printf("%s: width %d rows (breadth first %d, candidate %d)\n", what, (*pm)->tree_width, wb, wc);
  tree_free(&bfs);
  tree_free(&cand);
}

/* Free a scene and its model. */
static void close_scene(ks_scene **sc, ks_model **m) {
  ks_model_free(m);
  ks_scene_free(sc);
}

/* The generated ladders, rope ladders and rows of four-bars. */
static void case_generated(void) {
  ks_scene *sc;
  ks_model *m;
  check_generated("ladder", 20, 1, "upin", 10, 100, &sc, &m);
  if (m) { /* the comb: rung k on lower k, upper k on rung k, the lower rail from the ground */
    check_parent("ladder 20", sc, m, "rung", "lower", 0, 1, 20);
    check_parent("ladder 20", sc, m, "upper", "rung", 0, 1, 20);
    check_parent("ladder 20", sc, m, "lower", "lower", -1, 2, 20);
    int l1 = ks_scene_body_index(sc, "lower1");
    CHECK(l1 >= 0 && m->body_tree_parent[l1] == -1, "ladder 20: lower1 not on the ground");
  }
  close_scene(&sc, &m);
  check_generated("ladder", 3, 1, "upin", 10, 15, &sc, &m);
  close_scene(&sc, &m);
  check_generated("ropeladder", 20, 1, "rball", 6, 60, &sc, &m);
  if (m) {
    check_parent("ropeladder 20", sc, m, "rung", "left", 0, 1, 20);
    check_parent("ropeladder 20", sc, m, "right", "rung", 0, 1, 20);
    check_parent("ropeladder 20", sc, m, "left", "left", -1, 2, 20);
  }
  close_scene(&sc, &m);
  check_generated("fourbars", 20, 0, "right", 10, 10, &sc, &m);
  close_scene(&sc, &m);
  check_generated("ropeladder", 1000, 1, "rball", 6, 3000, &sc, &m);
  close_scene(&sc, &m);
  check_generated("fourbars", 1000, 0, "right", 10, 10, &sc, &m);
  close_scene(&sc, &m);
}

/* A two-rung ladder (gen ladder's topology and joint order: lpin, upin, foot,
 * head) with head_type heads and upin_type upper pins, rungs along y in body
 * axes; every frame identity, consistent at q = 0. */
static char *ladder2_text(const char *head_type, const char *upin_type) {
  return tu_strf(
      "{\"bodies\": ["
      "{\"name\": \"lower1\", \"mass\": 1, \"inertia\": [0.1, 0.1, 0.1], \"position\": [0.5, 0, 0]},"
      "{\"name\": \"lower2\", \"mass\": 1, \"inertia\": [0.1, 0.1, 0.1], \"position\": [1.5, 0, 0]},"
      "{\"name\": \"upper1\", \"mass\": 1, \"inertia\": [0.1, 0.1, 0.1], \"position\": [0.5, 1, 0]},"
      "{\"name\": \"upper2\", \"mass\": 1, \"inertia\": [0.1, 0.1, 0.1], \"position\": [1.5, 1, 0]},"
      "{\"name\": \"rung1\", \"mass\": 1, \"inertia\": [0.1, 0.1, 0.1], \"position\": [1, 0.5, 0]},"
      "{\"name\": \"rung2\", \"mass\": 1, \"inertia\": [0.1, 0.1, 0.1], \"position\": [2, 0.5, 0]}],"
      " \"joints\": ["
      "{\"name\": \"lpin1\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"lower1\","
      " \"parent_frame\": {\"position\": [0, 0, 0]}, \"child_frame\": {\"position\": [-0.5, 0, 0]}},"
      "{\"name\": \"lpin2\", \"type\": \"revolute\", \"parent\": \"lower1\", \"child\": \"lower2\","
      " \"parent_frame\": {\"position\": [0.5, 0, 0]}, \"child_frame\": {\"position\": [-0.5, 0, 0]}},"
      "{\"name\": \"upin1\", \"type\": \"%s\", \"parent\": \"ground\", \"child\": \"upper1\","
      " \"parent_frame\": {\"position\": [0, 1, 0]}, \"child_frame\": {\"position\": [-0.5, 0, 0]}},"
      "{\"name\": \"upin2\", \"type\": \"%s\", \"parent\": \"upper1\", \"child\": \"upper2\","
      " \"parent_frame\": {\"position\": [0.5, 0, 0]}, \"child_frame\": {\"position\": [-0.5, 0, 0]}},"
      "{\"name\": \"foot1\", \"type\": \"revolute\", \"parent\": \"lower1\", \"child\": \"rung1\","
      " \"parent_frame\": {\"position\": [0.5, 0, 0]}, \"child_frame\": {\"position\": [0, -0.5, 0]}},"
      "{\"name\": \"foot2\", \"type\": \"revolute\", \"parent\": \"lower2\", \"child\": \"rung2\","
      " \"parent_frame\": {\"position\": [0.5, 0, 0]}, \"child_frame\": {\"position\": [0, -0.5, 0]}},"
      "{\"name\": \"head1\", \"type\": \"%s\", \"parent\": \"upper1\", \"child\": \"rung1\","
      " \"parent_frame\": {\"position\": [0.5, 0, 0]}, \"child_frame\": {\"position\": [0, 0.5, 0]}},"
      "{\"name\": \"head2\", \"type\": \"%s\", \"parent\": \"upper2\", \"child\": \"rung2\","
      " \"parent_frame\": {\"position\": [0.5, 0, 0]}, \"child_frame\": {\"position\": [0, 0.5, 0]}}]}",
      upin_type, upin_type, head_type, head_type);
}

/* One two-rung ladder: the tree chosen (breadth first or the candidate), its cut and width. */
static void check_ladder2(const char *head_type, int want_candidate, const char *cut_prefix, int want, int want_bfs) {
  char what[64];
  snprintf(what, sizeof what, "ladder of 2, %s heads, spherical upper pins", head_type);
  char *text = ladder2_text(head_type, "spherical");
  ks_scene *sc;
  ks_model *m;
  if (!tu_model_open(text, 0, &sc, &m)) {
    tree bfs, cand, mine = model_tree(m);
    int wb, wc, is;
    widths(what, m, &bfs, &cand, &wb, &wc, &is);
    CHECK(is == (want_candidate ? 1 : 0), "%s: the tree is %s", what,
          is == 0 ? "breadth first" : is == 1 ? "the candidate" : "neither reference");
    check_cut(what, sc, m, &mine, cut_prefix);
    CHECK(m->tree_width == want && wb == want_bfs && wc == 6, "%s: widths %d (breadth first %d, candidate %d), want %d (%d, 6)",
          what, m->tree_width, wb, wc, want, want_bfs);
    tree_free(&bfs);
    tree_free(&cand);
    close_scene(&sc, &m);
  }
  free(text);
}

/* The 8-row threshold: kept at 8 although the candidate is smaller, left at 10. */
static void case_threshold(void) {
  check_ladder2("universal", 0, "head", 8, 8);
  check_ladder2("revolute", 1, "upin", 6, 10);
}

/* Today's tree for one scene file (breadth first, every array), its width by both algorithms. */
static void check_scene_file(const char *path, int *nscene) {
  ks_scene *sc;
  ks_model *m;
  if (tu_model_open(path, 1, &sc, &m)) return;
  tree bfs, cand;
  int wb, wc, is;
  widths(path, m, &bfs, &cand, &wb, &wc, &is);
  CHECK(is == 0, "%s: not the breadth-first tree", path);
  CHECK(m->tree_width == wb, "%s: width %d, breadth first %d", path, m->tree_width, wb);
  CHECK(wb <= 8 || wc >= wb, "%s: width %d rows kept over a candidate of %d", path, wb, wc);
  printf("%s: width %d rows (candidate %d)\n", path, m->tree_width, wc);
  (*nscene)++;
  tree_free(&bfs);
  tree_free(&cand);
  close_scene(&sc, &m);
}

/* Every JSON scene under dir, bad/ folders left out. */
static void scan_scenes(const char *dir, int *nscene) {
  DIR *d = opendir(dir);
  CHECK(d, "cannot open %s", dir);
  for (struct dirent *e; d && (e = readdir(d));) {
    if (e->d_name[0] == '.' || !strcmp(e->d_name, "bad")) continue;
    char *p = tu_strf("%s/%s", dir, e->d_name);
    struct stat st;
    size_t len = strlen(e->d_name);
    if (!stat(p, &st) && S_ISDIR(st.st_mode)) scan_scenes(p, nscene);
    else if (len > 5 && !strcmp(e->d_name + len - 5, ".json")) check_scene_file(p, nscene);
    free(p);
  }
  if (d) closedir(d);
}

/* The repository's scenes keep today's tree. */
static void case_scenes(const char *app_dir, const char *test_dir) {
  int napp = 0, ntest = 0;
  scan_scenes(app_dir, &napp);
  scan_scenes(test_dir, &ntest);
  CHECK(napp >= 8 && ntest >= 7, "%d app scenes, %d test scenes", napp, ntest);
}

/* A pseudo-random number in [0, n) (a fixed LCG: the same graphs every run). */
static int rand_below(unsigned long long *state, int n) {
  *state = *state * 6364136223846793005ULL + 1442695040888963407ULL;
  return (int)((*state >> 33) % (unsigned long long)n);
}

/* Random graphs, only the arrays the trees and the widths read: ks_tree_width
 * against the literal width on the breadth-first and the candidate trees. */
static void case_random(void) {
  unsigned long long state = 12345;
  int nbad = 0;
  for (int g = 0; g < 2000; g++) {
    ks_model m;
    memset(&m, 0, sizeof m);
    m.nbody = 1 + rand_below(&state, 30);
    m.njoint = rand_below(&state, 70);
    int nb = m.nbody, nj = m.njoint;
    m.joint_parent = calloc((size_t)nj + 1, sizeof(int));
    m.joint_child = calloc((size_t)nj + 1, sizeof(int));
    m.joint_type = calloc((size_t)nj + 1, sizeof(int));
    m.joint_nrow = calloc((size_t)nj + 1, sizeof(int));
    m.body_tree_parent = calloc((size_t)nb + 1, sizeof(int));
    m.body_tree_joint = calloc((size_t)nb + 1, sizeof(int));
    m.tree_order = calloc((size_t)nb + 1, sizeof(int));
    m.joint_in_tree = calloc((size_t)nj + 1, sizeof(int));
    m.joint_reversed = calloc((size_t)nj + 1, sizeof(int));
    if (!m.joint_parent || !m.joint_child || !m.joint_type || !m.joint_nrow || !m.body_tree_parent ||
        !m.body_tree_joint || !m.tree_order || !m.joint_in_tree || !m.joint_reversed)
      abort();
    for (int j = 0; j < nj; j++) {
      int a = rand_below(&state, nb + 1) - 1, b; /* -1: the ground */
      do b = rand_below(&state, nb + 1) - 1; while (b == a);
      m.joint_parent[j] = a;
      m.joint_child[j] = b;
      m.joint_type[j] = rand_below(&state, 6) ? KS_JOINT_REVOLUTE : KS_JOINT_DISTANCE;
      m.joint_nrow[j] = m.joint_type[j] == KS_JOINT_DISTANCE ? 1 : 1 + rand_below(&state, 6);
    }
    for (int all = 0; all < 2; all++) {
      tree t = model_tree(&m);
      tree_reference(&m, all, &t);
      m.ntree = t.ntree;
      int fast = -1, lit = width_literal(&m, &t);
      CHECK(ks_tree_width(&m, &fast) == 0, "graph %d: ks_tree_width failed", g);
      if (fast != lit && nbad++ < 5)
        CHECK(0, "graph %d (%d bodies, %d joints, %s tree): ks_tree_width %d, by the definition %d", g, nb, nj,
              all ? "breadth-first" : "candidate", fast, lit);
    }
    free(m.joint_parent); free(m.joint_child); free(m.joint_type); free(m.joint_nrow); free(m.body_tree_parent);
    free(m.body_tree_joint); free(m.tree_order); free(m.joint_in_tree); free(m.joint_reversed);
  }
  CHECK(nbad == 0, "%d random graphs with different widths", nbad);
}

int main(int argc, char **argv) {
  const char *c = argc > 1 ? argv[1] : "";
  if (!strcmp(c, "generated")) case_generated();
  else if (!strcmp(c, "threshold")) case_threshold();
  else if (!strcmp(c, "random")) case_random();
  else if (!strcmp(c, "scenes") && argc > 3) case_scenes(argv[2], argv[3]);
  else {
    fprintf(stderr, "usage: test_tree_width generated|threshold|random|scenes APP_SCENE_DIR TEST_SCENE_DIR\n");
    return 2;
  }
  return tu_result(c);
}
