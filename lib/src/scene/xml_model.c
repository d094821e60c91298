/* XML plumbing of the URDF and MJCF importers (xml_model.h): expat into an
 * element tree, messages at FILE:LINE:COLUMN with the element path, the
 * warnings for what no importer read, number lists, the scene builder and
 * its checks, and the frame math both formats need. */
#define _XOPEN_SOURCE 700 /* realpath (<include>): not in <stdlib.h> under -std=c11 with POSIX 2008 alone */
#include "scene/xml_model.h"

#include <errno.h>
#include <expat.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/spatial.h"
#include "scene/scene_check.h"

#define PATH_LEN KS_PATH_LEN
#define ARENA_BLOCK 65536
/* Relative slack of the inertia checks (as the JSON loader's triangle slack). */
#define INERTIA_SLACK 1e-9

/* ---------------------------------------------------------------------------
 * The element tree.
 * ------------------------------------------------------------------------- */

/* A block of the arena. */
typedef struct arena_block {
  struct arena_block *next;
  size_t used, cap;
  max_align_t data[];
} arena_block;

struct xml_doc {
  arena_block *blocks;
  xml_node *root;
};

/* n bytes from the arena, aligned; NULL when out of memory. */
static void *arena_alloc(xml_doc *d, size_t n) {
  n = (n + sizeof(max_align_t) - 1) / sizeof(max_align_t) * sizeof(max_align_t);
  arena_block *b = d->blocks;
  if (!b || b->cap - b->used < n) {
    size_t cap = n > ARENA_BLOCK ? n : ARENA_BLOCK;
    b = malloc(sizeof *b + cap);
    if (!b) return NULL;
    b->next = d->blocks;
    b->used = 0;
    b->cap = cap;
    d->blocks = b;
  }
  void *p = (char *)b->data + b->used;
  b->used += n;
  return p;
}

/* Copy of a string in the arena. */
static const char *arena_string(xml_doc *d, const char *s) {
  size_t n = strlen(s) + 1;
  char *r = arena_alloc(d, n);
  if (r) memcpy(r, s, n);
  return r;
}

/* State of the parse. */
typedef struct {
  xml_doc *d;
  XML_Parser p;
  xml_node *cur;  /* the open element */
  xml_node *root; /* the first element */
  int failed;     /* out of memory */
} parse_state;

/* expat: an element opens. */
static void on_start(void *ud, const XML_Char *name, const XML_Char **atts) {
  parse_state *ps = ud;
  if (ps->failed) return;
  xml_node *n = arena_alloc(ps->d, sizeof *n);
  int na = 0;
  while (atts[2 * na]) na++;
  if (n) {
    memset(n, 0, sizeof *n);
    n->name = arena_string(ps->d, name);
    n->attr = na ? arena_alloc(ps->d, (size_t)na * sizeof *n->attr) : NULL;
  }
  if (!n || !n->name || (na && !n->attr)) {
    ps->failed = 1;
    XML_StopParser(ps->p, XML_FALSE);
    return;
  }
  for (int i = 0; i < na; i++) {
    n->attr[i].name = arena_string(ps->d, atts[2 * i]);
    n->attr[i].value = arena_string(ps->d, atts[2 * i + 1]);
    n->attr[i].used = 0;
    if (!n->attr[i].name || !n->attr[i].value) {
      ps->failed = 1;
      XML_StopParser(ps->p, XML_FALSE);
      return;
    }
  }
  n->nattr = na;
  XML_Size line = XML_GetCurrentLineNumber(ps->p), col = XML_GetCurrentColumnNumber(ps->p);
  n->line = line < INT_MAX ? (int)line : INT_MAX;
  n->column = col < INT_MAX ? (int)col + 1 : INT_MAX;
  n->parent = ps->cur;
  if (ps->cur) {
    if (ps->cur->last)
      ps->cur->last->next = n;
    else
      ps->cur->first = n;
    ps->cur->last = n;
  } else {
    ps->root = n;
  }
  ps->cur = n;
}

/* expat: an element closes. */
static void on_end(void *ud, const XML_Char *name) {
  parse_state *ps = ud;
  (void)name;
  if (!ps->failed && ps->cur) ps->cur = ps->cur->parent;
}

/* Parse XML text into elements of d's arena; *root gets the top element. */
static int parse_into(xml_doc *d, const char *text, size_t len, const char *source, xml_node **root, ks_error *err) {
  *root = NULL;
  XML_Parser p = XML_ParserCreate("UTF-8");
  if (!p) return ks_error_set(err, KS_ERR_MEMORY, "%s: out of memory", source);
  parse_state ps = {d, p, NULL, NULL, 0};
  XML_SetUserData(p, &ps);
  XML_SetElementHandler(p, on_start, on_end);
  enum XML_Status st = XML_STATUS_OK;
  size_t off = 0;
  do { /* XML_Parse takes an int length */
    size_t chunk = len - off < (size_t)INT_MAX / 2 ? len - off : (size_t)INT_MAX / 2;
    st = XML_Parse(p, text + off, (int)chunk, off + chunk == len);
    off += chunk;
  } while (st == XML_STATUS_OK && off < len);
  int rc = KS_OK;
  if (ps.failed) {
    rc = ks_error_set(err, KS_ERR_MEMORY, "%s: out of memory", source);
  } else if (st != XML_STATUS_OK) {
    rc = ks_error_set(err, KS_ERR_SCENE, "%s:%lu:%lu: malformed XML: %s", source,
                      (unsigned long)XML_GetCurrentLineNumber(p),
                      (unsigned long)XML_GetCurrentColumnNumber(p) + 1,
                      XML_ErrorString(XML_GetErrorCode(p)));
  } else if (!ps.root) {
    rc = ks_error_set(err, KS_ERR_SCENE, "%s:1:1: malformed XML: no element", source);
  }
  XML_ParserFree(p);
  if (!rc) *root = ps.root;
  return rc;
}

/* Parse XML text into a tree. */
int xml_parse(const char *text, size_t len, const char *source, xml_doc **out, ks_error *err) {
  *out = NULL;
  xml_doc *d = calloc(1, sizeof *d);
  if (!d) return ks_error_set(err, KS_ERR_MEMORY, "%s: out of memory", source);
  int rc = parse_into(d, text, len, source, &d->root, err);
  if (rc) {
    xml_free(&d);
    return rc;
  }
  *out = d;
  return KS_OK;
}

/* The root element. */
xml_node *xml_root(const xml_doc *d) { return d->root; }

/* Free a document. */
void xml_free(xml_doc **d) {
  if (!d || !*d) return;
  for (arena_block *b = (*d)->blocks, *nx; b; b = nx) {
    nx = b->next;
    free(b);
  }
  free(*d);
  *d = NULL;
}

/* Next element in document order within top's subtree. */
xml_node *xml_next(const xml_node *n, const xml_node *top, int descend) {
  if (descend && n->first) return n->first;
  for (; n && n != top; n = n->parent)
    if (n->next) return n->next;
  return NULL;
}

/* First child named name; marked known. */
xml_node *xml_child(xml_node *n, const char *name) {
  for (xml_node *k = n->first; k; k = k->next)
    if (!strcmp(k->name, name)) {
      k->known = 1;
      return k;
    }
  return NULL;
}

/* An attribute's value; marked used. */
const char *xml_get(xml_node *n, const char *name) {
  for (int i = 0; i < n->nattr; i++)
    if (!strcmp(n->attr[i].name, name)) {
      n->attr[i].used = 1;
      return n->attr[i].value;
    }
  return NULL;
}

/* Mark a subtree known and read. */
void xml_ignore(xml_node *n) {
  for (xml_node *k = n; k; k = xml_next(k, n, 1)) {
    k->known = 1;
    for (int i = 0; i < k->nattr; i++) k->attr[i].used = 1;
  }
}

/* Add an attribute (arena copy of the array, the strings shared). */
int xml_attr_add(xml_doc *d, xml_node *n, const char *name, const char *value) {
  xml_attr *a = arena_alloc(d, (size_t)(n->nattr + 1) * sizeof *a);
  if (!a) return KS_ERR_MEMORY;
  if (n->nattr) memcpy(a, n->attr, (size_t)n->nattr * sizeof *a);
  a[n->nattr] = (xml_attr){name, value, 1};
  n->attr = a;
  n->nattr++;
  return KS_OK;
}

/* The value of attribute name without marking it. */
static const char *peek(const xml_node *n, const char *name) {
  for (int i = 0; i < n->nattr; i++)
    if (!strcmp(n->attr[i].name, name)) return n->attr[i].value;
  return NULL;
}

/* ---------------------------------------------------------------------------
 * Messages.
 * ------------------------------------------------------------------------- */

/* One path segment: NAME[name-attribute], NAME[k] among same-named siblings, or NAME. */
static void segment(char out[96], const xml_node *n) {
  const char *nm = peek(n, "name");
  if (nm) {
    snprintf(out, 96, "%s[%s]", n->name, nm);
    return;
  }
  int k = 0, same = 0;
  if (n->parent)
    for (const xml_node *s = n->parent->first; s; s = s->next) {
      if (strcmp(s->name, n->name)) continue;
      if (s == n) k = same;
      same++;
    }
  if (same > 1)
    snprintf(out, 96, "%s[%d]", n->name, k);
  else
    snprintf(out, 96, "%s", n->name);
}

/* Element path from the root ("robot/joint[knee]/axis"), its start cut to ".../" when long. */
static void node_path(char out[PATH_LEN], const xml_node *n) {
  char buf[PATH_LEN];
  size_t at = PATH_LEN - 1; /* written backwards into buf[at..] */
  buf[at] = 0;
  for (const xml_node *k = n; k; k = k->parent) {
    char seg[96];
    segment(seg, k);
    size_t l = strlen(seg) + (k != n);
    if (l + 4 > at) { /* no room: mark the cut */
      memcpy(buf + at - 4, ".../", 4);
      at -= 4;
      break;
    }
    at -= l;
    memcpy(buf + at, seg, strlen(seg));
    if (k != n) buf[at + l - 1] = '/';
  }
  memcpy(out, buf + at, PATH_LEN - at);
}

int xml_fail(xml_ctx *c, const xml_node *n, const char *fmt, ...) {
  KS_FORMAT_MESSAGE(msg, fmt);
  char path[PATH_LEN];
  node_path(path, n);
  return ks_error_set(c->err, KS_ERR_SCENE, "%s:%d:%d: %s: %s", n->src ? n->src : c->src, n->line, n->column, path,
                      msg);
}

int xml_fail_memory(xml_ctx *c) { return ks_error_set(c->err, KS_ERR_MEMORY, "%s: out of memory", c->src); }

/* Append a formatted warning line to the scene. */
static int push_warning(xml_ctx *c, const char *line_in) {
  ks_scene *s = c->s;
  if (s->nwarning == c->warn_cap) {
    int cap = c->warn_cap ? 2 * c->warn_cap : 8;
    char **w = realloc(s->warnings, (size_t)cap * sizeof *w);
    if (!w) return xml_fail_memory(c);
    s->warnings = w;
    c->warn_cap = cap;
  }
  size_t len = 4 * strlen(line_in) + 1; /* room for escapes */
  char *line = malloc(len);
  if (!line) return xml_fail_memory(c);
  snprintf(line, len, "%s", line_in);
  ks_text_escape_controls(line, len); /* scene.h: one line each */
  s->warnings[s->nwarning++] = line;
  return KS_OK;
}

int xml_warn(xml_ctx *c, const xml_node *n, const char *fmt, ...) {
  KS_FORMAT_MESSAGE(msg, fmt);
  char path[PATH_LEN], line[2 * KS_ERROR_TEXT];
  node_path(path, n);
  snprintf(line, sizeof line, "%s:%d:%d: %s: %s", n->src ? n->src : c->src, n->line, n->column, path, msg);
  return push_warning(c, line);
}

/* Warnings for what no importer read. */
int xml_warn_unused(xml_ctx *c, xml_node *top, const char *(*hint)(const xml_node *n)) {
  int rc = KS_OK;
  for (xml_node *n = top->first; n && !rc;) {
    if (!n->known) {
      const char *why = hint ? hint(n) : NULL;
      rc = xml_warn(c, n, "unsupported element <%s>, ignored%s%s", n->name, why ? ": " : "", why ? why : "");
      n = xml_next(n, top, 0);
      continue;
    }
    char list[KS_ERROR_TEXT] = "";
    size_t len = 0;
    int count = 0;
    for (int i = 0; i < n->nattr; i++) {
      const xml_attr *a = &n->attr[i];
      if (a->used || !strncmp(a->name, "xmlns", 5)) continue;
      int w = snprintf(list + len, sizeof list - len, "%s'%s'", count ? ", " : "", a->name);
      if (w > 0) len = len + (size_t)w < sizeof list ? len + (size_t)w : sizeof list - 1;
      count++;
    }
    if (count)
      rc = xml_warn(c, n, "unsupported attribute%s %s of <%s>, ignored", count > 1 ? "s" : "", list, n->name);
    n = xml_next(n, top, 1);
  }
  return rc;
}

/* ---------------------------------------------------------------------------
 * <include>.
 * ------------------------------------------------------------------------- */

/* A file of the model: its name in messages, its real path (NULL: unknown),
 * the <include> that brought it in (NULL: the document itself). */
typedef struct {
  const char *name;
  char *real;
  const xml_node *by;
} inc_file;

/* The whole of file path into *buf (malloc'd) and *len; 0 or an errno value. */
static int read_whole(const char *path, char **buf, size_t *len) {
  FILE *fp = fopen(path, "rb");
  *buf = NULL;
  *len = 0;
  if (!fp) return errno ? errno : EIO;
  size_t cap = 1 << 16;
  char *b = malloc(cap);
  while (b) {
    *len += fread(b + *len, 1, cap - *len, fp);
    if (*len < cap) break;
    char *nb = cap <= SIZE_MAX / 2 ? realloc(b, cap *= 2) : NULL;
    if (!nb) free(b);
    b = nb;
  }
  int e = !b ? ENOMEM : ferror(fp) ? EIO : 0;
  fclose(fp);
  if (e) free(b);
  else *buf = b;
  return e;
}

/* The file record of element n (index into f). */
static int file_of(const inc_file *f, int nf, const xml_node *n) {
  for (int i = 1; i < nf; i++)
    if (f[i].name == n->src) return i;
  return 0;
}

/* Expand the <include> element n: its elements take its place, *next the first of them. */
static int include_one(xml_doc *d, xml_ctx *c, xml_node *n, inc_file **files, int *nf, int *cap, xml_node **next) {
  const char *file = xml_get(n, "file");
  if (!file) return xml_fail(c, n, "required attribute 'file' is missing");
  n->known = 1;
  /* MuJoCo's rule: relative to the main file's directory; else relative to the including file's */
  const char *from = n->src ? n->src : c->src, *s0 = strrchr(c->src, '/'), *s1 = strrchr(from, '/');
  int d0 = file[0] == '/' || !s0 ? 0 : (int)(s0 - c->src + 1), d1 = file[0] == '/' || !s1 ? 0 : (int)(s1 - from + 1);
  char path[4096], alt[4096];
  if (snprintf(path, sizeof path, "%.*s%s", d0, c->src, file) >= (int)sizeof path ||
      snprintf(alt, sizeof alt, "%.*s%s", d1, from, file) >= (int)sizeof alt)
    return xml_fail(c, n, "included file '%s': the path is too long", file);
  char *real = realpath(path, NULL);
  int e0 = errno;
  if (!real && strcmp(path, alt)) {
    if (!(real = realpath(alt, NULL)))
      return xml_fail(c, n, "cannot read included file '%s' (relative to the main file, as MuJoCo) or '%s' (relative "
                      "to the including file): %s", path, alt, strerror(e0));
    memcpy(path, alt, sizeof path);
  }
  if (!real) return xml_fail(c, n, "cannot read included file '%s': %s", path, strerror(e0));
  int me = file_of(*files, *nf, n);
  for (int i = 0; i < *nf; i++) {
    if (!(*files)[i].real || strcmp((*files)[i].real, real)) continue;
    int cycle = 0;
    for (int k = me;; k = file_of(*files, *nf, (*files)[k].by)) {
      if (k == i) cycle = 1;
      if (!(*files)[k].by) break;
    }
    free(real);
    if (cycle) return xml_fail(c, n, "include cycle: '%s' includes '%s', which is being included already", from, path);
    return xml_fail(c, n, "'%s' is included a second time (first at %s:%d): a file is included at most once", path,
                    (*files)[i].by->src ? (*files)[i].by->src : c->src, (*files)[i].by->line);
  }
  const char *name = arena_string(d, path);
  if (*nf == *cap) {
    int nc = *cap ? 2 * *cap : 8;
    inc_file *g = realloc(*files, (size_t)nc * sizeof *g);
    if (!g) name = NULL;
    else *files = g, *cap = nc;
  }
  if (!name || *nf == *cap) {
    free(real);
    return xml_fail_memory(c);
  }
  (*files)[(*nf)++] = (inc_file){name, real, n};
  char *text;
  size_t len;
  int e = read_whole(path, &text, &len);
  if (e) return xml_fail(c, n, "cannot read included file '%s': %s", path, strerror(e));
  xml_node *root;
  int rc = parse_into(d, text, len, name, &root, c->err);
  free(text);
  if (rc) return rc;
  for (xml_node *k = root; k; k = xml_next(k, root, 1)) k->src = name;
  if (!root->first)
    return xml_fail(c, n, "included file '%s' has no element below its top element <%s>", path, root->name);
  xml_node *p = n->parent, *prev = NULL;
  for (xml_node *k = p->first; k != n; k = k->next) prev = k;
  for (xml_node *k = root->first; k; k = k->next) k->parent = p;
  if (prev) prev->next = root->first;
  else p->first = root->first;
  root->last->next = n->next;
  if (p->last == n) p->last = root->last;
  *next = root->first;
  return KS_OK;
}

int xml_expand_includes(xml_doc *d, xml_ctx *c) {
  xml_node *top = d->root;
  int nf = 0, cap = 8, rc = KS_OK;
  inc_file *files = malloc((size_t)cap * sizeof *files);
  if (!files) return xml_fail_memory(c);
  files[nf++] = (inc_file){c->src, realpath(c->src, NULL), NULL};
  for (xml_node *n = top->first; n && !rc;) {
    if (strcmp(n->name, "include")) {
      n = xml_next(n, top, 1);
      continue;
    }
    rc = include_one(d, c, n, &files, &nf, &cap, &n);
  }
  for (int i = 0; i < nf; i++) free(files[i].real);
  free(files);
  return rc;
}

/* ---------------------------------------------------------------------------
 * Numbers.
 * ------------------------------------------------------------------------- */

/* White space of number lists. */
static int is_space(char ch) { return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r'; }

/* Scan the numbers of attribute value v (attribute attr of n): *count gets
 * how many there are, the first cap of them go to out. */
static int scan_numbers(xml_ctx *c, const xml_node *n, const char *attr, const char *v, double *out, size_t cap,
                        size_t *count) {
  size_t k = 0;
  for (const char *p = v;;) {
    while (is_space(*p)) p++;
    if (!*p) break;
    char *end;
    double x = strtod(p, &end);
    if (end == p || (*end && !is_space(*end))) {
      const char *e = p;
      while (*e && !is_space(*e)) e++;
      return xml_fail(c, n, "attribute %s=\"%.60s\": '%.*s' is not a number", attr, v, (int)(e - p > 40 ? 40 : e - p), p);
    }
    if (!isfinite(x)) return xml_fail(c, n, "attribute %s=\"%.60s\": not a finite number", attr, v);
    if (k < cap) out[k] = x;
    k++;
    p = end;
  }
  *count = k;
  return KS_OK;
}

int xml_numbers(xml_ctx *c, xml_node *n, const char *attr, double *out, int min, int max, int *count,
                int *present) {
  const char *v = xml_get(n, attr);
  if (present) *present = v != NULL;
  if (!v) return KS_OK;
  double tmp[16];
  size_t k;
  int rc = scan_numbers(c, n, attr, v, tmp, max < 16 ? (size_t)max : 16, &k);
  if (rc) return rc;
  if (k < (size_t)min || k > (size_t)max) {
    if (min == max)
      return xml_fail(c, n, "attribute %s=\"%.60s\": expected %d number%s, got %zu", attr, v, min, min == 1 ? "" : "s", k);
    return xml_fail(c, n, "attribute %s=\"%.60s\": expected %d to %d numbers, got %zu", attr, v, min, max, k);
  }
  memcpy(out, tmp, k * sizeof *out);
  if (count) *count = (int)k;
  return KS_OK;
}

int xml_number_list(xml_ctx *c, xml_node *n, const char *attr, double **out, int *count, int *present) {
  const char *v = xml_get(n, attr);
  *out = NULL;
  *count = 0;
  if (present) *present = v != NULL;
  if (!v) return KS_OK;
  size_t k;
  int rc = scan_numbers(c, n, attr, v, NULL, 0, &k);
  if (rc) return rc;
  if (k > (size_t)INT_MAX / 2) return xml_fail(c, n, "attribute %s: too many numbers", attr);
  if (!k) return KS_OK;
  if (!(*out = malloc(k * sizeof **out))) return xml_fail_memory(c);
  scan_numbers(c, n, attr, v, *out, k, &k);
  *count = (int)k;
  return KS_OK;
}

int xml_number(xml_ctx *c, xml_node *n, const char *attr, double *out, int *present) {
  return xml_numbers(c, n, attr, out, 1, 1, NULL, present);
}

/* ---------------------------------------------------------------------------
 * The scene being built.
 * ------------------------------------------------------------------------- */

/* Copy of a string, or NULL. */
static char *copy_string(const char *s) {
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d) memcpy(d, s, n);
  return d;
}

int xml_ctx_init(xml_ctx *c, const char *src, ks_error *err) {
  memset(c, 0, sizeof *c);
  c->src = src;
  c->err = err;
  c->s = calloc(1, sizeof *c->s);
  if (!c->s || !(c->s->source = copy_string(src)) || !(c->s->name = copy_string("")))
    return xml_fail_memory(c);
  c->s->t_end = 1.0;
  c->s->dt_out = 0.01;
  return KS_OK;
}

void xml_ctx_free(xml_ctx *c) {
  ks_scene_free(&c->s);
  free(c->body_node);
  free(c->joint_node);
  c->body_node = c->joint_node = NULL;
}

/* Grow an array of elements of size sz (and its node array) to hold one more. */
static int grow(xml_ctx *c, void **arr, const xml_node ***nodes, int n, int *cap, size_t sz) {
  if (n < *cap) return KS_OK;
  if (*cap > INT_MAX / 4) return xml_fail_memory(c);
  int nc = *cap ? 2 * *cap : 16;
  void *a = realloc(*arr, (size_t)nc * sz);
  if (!a) return xml_fail_memory(c);
  *arr = a;
  const xml_node **b = realloc(*nodes, (size_t)nc * sizeof *b);
  if (!b) return xml_fail_memory(c);
  *nodes = b;
  *cap = nc;
  return KS_OK;
}

int xml_add_body(xml_ctx *c, const xml_node *n, const char *name) {
  ks_scene *s = c->s;
  void *arr = s->bodies;
  int rc = grow(c, &arr, &c->body_node, s->nbody, &c->body_cap, sizeof *s->bodies);
  s->bodies = arr;
  if (rc) return rc;
  ks_scene_body *b = &s->bodies[s->nbody];
  memset(b, 0, sizeof *b);
  b->rotation[0] = 1;
  if (!(b->name = copy_string(name))) return xml_fail_memory(c);
  c->body_node[s->nbody] = n;
  return s->nbody++;
}

int xml_add_joint(xml_ctx *c, const xml_node *n, const char *name, ks_joint_type type) {
  ks_scene *s = c->s;
  void *arr = s->joints;
  int rc = grow(c, &arr, &c->joint_node, s->njoint, &c->joint_cap, sizeof *s->joints);
  s->joints = arr;
  if (rc) return rc;
  ks_scene_joint *j = &s->joints[s->njoint];
  memset(j, 0, sizeof *j);
  j->type = type;
  j->parent = j->child = -1;
  j->parent_rot[0] = j->child_rot[0] = 1;
  j->nq = ks_joint_type_nq(type);
  j->nu = ks_joint_type_nu(type);
  if (type == KS_JOINT_SPHERICAL) j->q0[0] = 1;
  if (type == KS_JOINT_FREE) j->q0[3] = 1;
  if (!(j->name = copy_string(name))) return xml_fail_memory(c);
  c->joint_node[s->njoint] = n;
  return s->njoint++;
}

int xml_check_inertia(xml_ctx *c, const xml_node *n, const char *what, const double in[6]) {
  /* Sylvester: the tensor is positive definite when its leading minors are;
   * the principal moments obey the triangle inequality when the second-moment
   * matrix S = tr(I)/2 - I (= the integral of r r^T dm) is positive semi-definite,
   * i.e. all its principal minors are >= 0 (with a relative slack). */
  const double a = in[0], b = in[1], d = in[2], xy = in[3], xz = in[4], yz = in[5];
  double tr = a + b + d, sc = fabs(a) + fabs(b) + fabs(d) + fabs(xy) + fabs(xz) + fabs(yz);
  double m2 = a * b - xy * xy, m3 = a * (b * d - yz * yz) - xy * (xy * d - yz * xz) + xz * (xy * yz - b * xz);
  if (!(a > 0 && m2 > 0 && m3 > 0 && isfinite(m3)))
    return xml_fail(c, n, "%s: inertia [%.6g %.6g %.6g %.6g %.6g %.6g] (Ixx Iyy Izz Ixy Ixz Iyz) is not positive definite",
                    what, a, b, d, xy, xz, yz);
  const double S[6] = {tr / 2 - a, tr / 2 - b, tr / 2 - d, -xy, -xz, -yz};
  double e = INERTIA_SLACK * sc;
  double s2a = S[0] * S[1] - S[3] * S[3], s2b = S[0] * S[2] - S[4] * S[4], s2c = S[1] * S[2] - S[5] * S[5];
  double s3 = S[0] * (S[1] * S[2] - S[5] * S[5]) - S[3] * (S[3] * S[2] - S[5] * S[4]) +
              S[4] * (S[3] * S[5] - S[1] * S[4]);
  if (S[0] < -e || S[1] < -e || S[2] < -e || s2a < -e * sc || s2b < -e * sc || s2c < -e * sc || s3 < -e * sc * sc)
    return xml_fail(c, n,
                    "%s: inertia [%.6g %.6g %.6g %.6g %.6g %.6g] (Ixx Iyy Izz Ixy Ixz Iyz): its principal moments break "
                    "the triangle inequality (each must be at most the sum of the other two)",
                    what, a, b, d, xy, xz, yz);
  return KS_OK;
}

/* A body or joint name fit for CSV columns; 0 or the error. */
static int check_name(xml_ctx *c, const xml_node *n, const char *kind, const char *name) {
  if (!name[0]) return xml_fail(c, n, "empty %s name", kind);
  for (const char *p = name; *p; p++)
    if ((unsigned char)*p < 0x20 || *p == ',' || *p == '"' || *p == 0x7f)
      return xml_fail(c, n, "%s name '%s' contains a comma, a double quote or a control character (names become CSV column names)",
                      kind, name);
  return KS_OK;
}

/* For qsort: by name, then index. */
static int by_name(const void *pa, const void *pb) {
  const xml_name *a = pa, *b = pb;
  int r = strcmp(a->name, b->name);
  return r ? r : (a->index > b->index) - (a->index < b->index);
}

void xml_names_sort(xml_name *v, int n) {
  if (n > 1) qsort(v, (size_t)n, sizeof *v, by_name);
}

int xml_names_find(const xml_name *v, int n, const char *name) {
  int lo = 0, hi = n - 1;
  while (lo <= hi) {
    int mid = lo + (hi - lo) / 2, r = strcmp(v[mid].name, name);
    if (!r) {
      while (mid > 0 && !strcmp(v[mid - 1].name, name)) mid--;
      return v[mid].index;
    }
    if (r < 0) lo = mid + 1;
    else hi = mid - 1;
  }
  return -1;
}

int xml_set_title(xml_ctx *c, const char *title) {
  char *t = copy_string(title);
  if (!t) return xml_fail_memory(c);
  free(c->s->name);
  c->s->name = t;
  return KS_OK;
}

/* The first duplicate name of bodies (kind 0) or joints (1): an error at its later element. */
static int check_unique(xml_ctx *c, int kind) {
  const ks_scene *s = c->s;
  int n = kind ? s->njoint : s->nbody;
  if (n < 2) return KS_OK;
  xml_name *ix = malloc((size_t)n * sizeof *ix);
  if (!ix) return xml_fail_memory(c);
  for (int i = 0; i < n; i++) ix[i] = (xml_name){kind ? s->joints[i].name : s->bodies[i].name, i};
  xml_names_sort(ix, n);
  int worst = -1, other = -1;
  for (int i = 1; i < n; i++)
    if (!strcmp(ix[i - 1].name, ix[i].name) && (worst < 0 || ix[i].index < worst)) {
      worst = ix[i].index;
      other = ix[i - 1].index;
    }
  free(ix);
  if (worst < 0) return KS_OK;
  const xml_node *w = kind ? c->joint_node[worst] : c->body_node[worst];
  const xml_node *o = kind ? c->joint_node[other] : c->body_node[other];
  return xml_fail(c, w, "duplicate %s name '%s' (also line %d)", kind ? "joint" : "body",
                  kind ? s->joints[worst].name : s->bodies[worst].name, o->line);
}

/* A warning of the numeric checks. */
static int warn_numbers(void *ctx, const char *path, const char *text) {
  xml_ctx *c = ctx;
  char line[2 * KS_ERROR_TEXT];
  snprintf(line, sizeof line, "%s: %s: %s", c->src, path, text);
  return push_warning(c, line);
}

/* Rewrite an error "SRC: bodies[K]..." / "SRC: joints[K]..." of the numeric
 * checks so that it starts with the element's place. */
static void locate_error(xml_ctx *c) {
  if (!c->err) return;
  size_t ls = strlen(c->src);
  const char *t = c->err->text;
  if (strncmp(t, c->src, ls) || strncmp(t + ls, ": ", 2)) return;
  const char *rest = t + ls + 2;
  int k = -1;
  const xml_node *n = NULL;
  if (sscanf(rest, "bodies[%d]", &k) == 1 && k >= 0 && k < c->s->nbody) n = c->body_node[k];
  else if (sscanf(rest, "joints[%d]", &k) == 1 && k >= 0 && k < c->s->njoint) n = c->joint_node[k];
  if (!n) return;
  char path[PATH_LEN], copy[KS_ERROR_TEXT];
  node_path(path, n);
  snprintf(copy, sizeof copy, "%s", rest);
  ks_error_set(c->err, c->err->code, "%s:%d:%d: %s: %s", c->src, n->line, n->column, path, copy);
}

int xml_finish(xml_ctx *c, ks_scene **out) {
  ks_scene *s = c->s;
  int rc;
  for (int i = 0; i < s->nbody; i++) {
    if ((rc = check_name(c, c->body_node[i], "body", s->bodies[i].name))) return rc;
    if (!strcmp(s->bodies[i].name, "ground"))
      return xml_fail(c, c->body_node[i], "body name 'ground' is reserved for kanesim's fixed world body");
  }
  for (int i = 0; i < s->njoint; i++)
    if ((rc = check_name(c, c->joint_node[i], "joint", s->joints[i].name))) return rc;
  if ((rc = check_unique(c, 0)) || (rc = check_unique(c, 1))) return rc;
  if ((rc = ks_scene_index_names(s, c->err))) return rc;
  rc = ks_scene_check_numbers(s, warn_numbers, c, c->err);
  if (rc) {
    locate_error(c);
    return rc;
  }
  *out = s;
  c->s = NULL;
  return KS_OK;
}

/* ---------------------------------------------------------------------------
 * Frame math.
 * ------------------------------------------------------------------------- */

xml_pose xml_pose_identity(void) {
  xml_pose p = {{1, 0, 0, 0}, {0, 0, 0}};
  return p;
}

xml_pose xml_pose_mul(const xml_pose *a, const xml_pose *b) {
  xml_pose r;
  double t[3];
  ks_quat_mul(r.q, a->q, b->q);
  ks_quat_normalize(r.q);
  ks_quat_rotate(t, a->q, b->p);
  ks_vec3_add(r.p, a->p, t);
  return r;
}

xml_pose xml_pose_between(const xml_pose *a, const xml_pose *b) {
  xml_pose r;
  double ac[4], d[3];
  ks_quat_conj(ac, a->q);
  ks_quat_mul(r.q, ac, b->q);
  ks_quat_normalize(r.q);
  ks_vec3_sub(d, b->p, a->p);
  ks_quat_rotate(r.p, ac, d);
  return r;
}

void xml_quat_rpy(double q[4], const double rpy[3]) {
  static const double ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0}, ez[3] = {0, 0, 1};
  double qx[4], qy[4], qz[4], t[4];
  ks_quat_from_axis_angle(qx, ex, rpy[0]);
  ks_quat_from_axis_angle(qy, ey, rpy[1]);
  ks_quat_from_axis_angle(qz, ez, rpy[2]);
  ks_quat_mul(t, qz, qy);
  ks_quat_mul(q, t, qx);
  ks_quat_normalize(q);
}

void xml_quat_z_to(double q[4], const double a[3]) {
  if (1 + a[2] < 1e-12) { /* a = -z: half a turn about x */
    q[0] = 0, q[1] = 1, q[2] = 0, q[3] = 0;
    return;
  }
  q[0] = 1 + a[2], q[1] = -a[1], q[2] = a[0], q[3] = 0;
  ks_quat_normalize(q);
}

void xml_inertia_rotate(double out[6], const double in[6], const double q[4]) {
  const double T[9] = {in[0], in[3], in[4], in[3], in[1], in[5], in[4], in[5], in[2]};
  double R[9], RT[9], M[9];
  ks_quat_to_mat(R, q);
  ks_mat3_mul(RT, R, T);
  ks_mat3_mult(M, RT, R);
  out[0] = M[0], out[1] = M[4], out[2] = M[8];
  out[3] = 0.5 * (M[1] + M[3]), out[4] = 0.5 * (M[2] + M[6]), out[5] = 0.5 * (M[5] + M[7]);
}

int xml_quat_unit(double q[4]) {
  for (int it = 0; it < 8; it++) {
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(n > 0) || !isfinite(n)) return -1;
    if (n == 1) return 0;
    for (int i = 0; i < 4; i++) q[i] /= n;
  }
  return 0;
}

/* ---------------------------------------------------------------------------
 * Entry point: by the root element.
 * ------------------------------------------------------------------------- */

int ks_scene_is_xml(const char *path, const char *text, size_t len) {
  if (path) {
    size_t n = strlen(path);
    static const char *const ext[] = {".urdf", ".xml", ".mjcf"};
    for (int i = 0; i < 3; i++) {
      size_t l = strlen(ext[i]);
      if (n > l && !strcmp(path + n - l, ext[i])) return 1;
    }
  }
  size_t i = 0;
  if (len >= 3 && !memcmp(text, "\xef\xbb\xbf", 3)) i = 3; /* a UTF-8 byte-order mark */
  while (i < len && (text[i] == ' ' || text[i] == '\t' || text[i] == '\n' || text[i] == '\r')) i++;
  return i < len && text[i] == '<';
}

int ks_scene_load_xml(const char *text, size_t len, const char *source, ks_scene **out, ks_error *err) {
  *out = NULL;
  xml_doc *d = NULL;
  int rc = xml_parse(text, len, source, &d, err);
  if (rc) return rc;
  xml_ctx c;
  rc = xml_ctx_init(&c, source, err);
  xml_node *root = xml_root(d);
  if (!rc) {
    root->known = 1;
    if (!strcmp(root->name, "robot"))
      rc = ks_urdf_import(d, &c);
    else if (!strcmp(root->name, "mujoco"))
      rc = ks_mjcf_import(d, &c);
    else
      rc = xml_fail(&c, root, "unknown root element <%s>: a URDF model starts with <robot>, an MJCF model with <mujoco>",
                    root->name);
  }
  if (!rc && c.s->nbody == 0) /* as the JSON loader: a robot of links without mass has nothing to move */
    rc = xml_fail(&c, root, "a scene needs at least one body (a link with an <inertial> mass)");
  if (!rc) rc = xml_finish(&c, out);
  xml_ctx_free(&c);
  xml_free(&d);
  return rc;
}
