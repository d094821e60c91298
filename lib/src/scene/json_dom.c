/* JSON text into a packed tree (json_dom.h): a recursive-descent parser that
 * gathers each container's children on a work stack and copies them into the
 * document's blocks when the container closes, strings decoded into the same
 * blocks. What jansson rejects is rejected here too (the loader then has
 * jansson say why, with its position). */
#define _DEFAULT_SOURCE /* MAP_ANONYMOUS, MAP_POPULATE */
#include "scene/json_dom.h"

#include <errno.h>
#include <locale.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

/* jansson's JSON_PARSER_MAX_DEPTH: the most values nested in one another
 * (2047 arrays around a number; 2048 around nothing). */
#define MAX_DEPTH 2048
/* Block sizes: the first 64 KB, each next one twice the last up to 8 MB (a
 * larger request gets a block of its own). Blocks of 1 MB and more are mapped
 * with their pages populated at once (MAP_POPULATE): faulting them in one at
 * a time was a third of the parse of a 10^5-body scene on a virtual machine. */
#define BLOCK_FIRST ((size_t)64 << 10)
#define BLOCK_MAX ((size_t)8 << 20)
#define BLOCK_MAPPED ((size_t)1 << 20)

/* One block of the document's storage. */
typedef struct block {
  struct block *next;
  size_t used, cap;
  int mapped;         /* 1: mmap'ed (munmap), 0: malloc'ed */
  max_align_t data[]; /* cap bytes */
} block;

struct ks_json_doc {
  ks_json root;
  block *blocks; /* newest first */
};

/* The parse: the text, the position, the work stacks. */
typedef struct {
  const char *t;
  size_t n, i;
  ks_json_doc *doc;
  ks_json *vals;          /* work stack of array elements */
  size_t nval, capval;
  ks_json_member *mems;   /* work stack of object members */
  size_t nmem, capmem;
  int depth;
  int oom;                /* out of memory (not a syntax error) */
  char point;             /* the locale's decimal point ('.' in the C locale) */
} parser;

/* size bytes (8-aligned) from the document's blocks; NULL when out of memory. */
static void *doc_alloc(parser *p, size_t size) {
  size = (size + 7) & ~(size_t)7;
  block *b = p->doc->blocks;
  if (!b || b->cap - b->used < size) {
    size_t cap = b ? (b->cap < BLOCK_MAX / 2 ? 2 * b->cap : BLOCK_MAX) : BLOCK_FIRST;
    if (cap < size) cap = size;
    int mapped = cap >= BLOCK_MAPPED;
    void *m = mapped ? mmap(NULL, sizeof(block) + cap, PROT_READ | PROT_WRITE,
                            MAP_PRIVATE | MAP_ANONYMOUS | MAP_POPULATE, -1, 0)
                     : malloc(sizeof(block) + cap);
    if (m == (mapped ? MAP_FAILED : NULL)) {
      p->oom = 1;
      return NULL;
    }
    b = m;
    b->mapped = mapped;
    b->used = 0;
    b->cap = cap;
    b->next = p->doc->blocks;
    p->doc->blocks = b;
  }
  void *r = (char *)b->data + b->used;
  b->used += size;
  return r;
}

/* Grow a work stack of element size sz to hold one more; 0 or -1 (out of memory). */
static int stack_grow(parser *p, void **base, size_t *cap, size_t count, size_t sz) {
  if (count < *cap) return 0;
  size_t nc = *cap ? 2 * *cap : 64;
  void *b = realloc(*base, nc * sz);
  if (!b) {
    p->oom = 1;
    return -1;
  }
  *base = b;
  *cap = nc;
  return 0;
}

/* Skip JSON whitespace. */
static void skip_ws(parser *p) {
  while (p->i < p->n) {
    char c = p->t[p->i];
    if (c != ' ' && c != '\t' && c != '\n' && c != '\r') return;
    p->i++;
  }
}

/* Length (2..4) of the valid UTF-8 sequence at s (up to end), 0 when invalid
 * (jansson's utf8_check_first / utf8_check_full: no overlong forms, no
 * surrogates, nothing above U+10FFFF). */
static int utf8_length(const unsigned char *s, const unsigned char *end) {
  unsigned c = s[0], v;
  int n;
  if (c >= 0xc2 && c <= 0xdf) n = 2, v = c & 0x1f;
  else if (c >= 0xe0 && c <= 0xef) n = 3, v = c & 0x0f;
  else if (c >= 0xf0 && c <= 0xf4) n = 4, v = c & 0x07;
  else return 0;
  if (end - s < n) return 0;
  for (int k = 1; k < n; k++) {
    if ((s[k] & 0xc0) != 0x80) return 0;
    v = (v << 6) | (s[k] & 0x3f);
  }
  if ((n == 3 && v < 0x800) || (n == 4 && v < 0x10000) || v > 0x10ffff || (v >= 0xd800 && v <= 0xdfff)) return 0;
  return n;
}

/* Value of the 4 hex digits at t, or -1. */
static long hex4(const char *t) {
  long v = 0;
  for (int k = 0; k < 4; k++) {
    char c = t[k];
    int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
    if (d < 0) return -1;
    v = v * 16 + d;
  }
  return v;
}

/* Append code point cp as UTF-8 at d; returns the bytes written. */
static int put_utf8(char *d, unsigned long cp) {
  if (cp < 0x80) {
    d[0] = (char)cp;
    return 1;
  }
  int n = cp < 0x800 ? 2 : cp < 0x10000 ? 3 : 4;
  for (int k = n - 1; k > 0; k--, cp >>= 6) d[k] = (char)(0x80 | (cp & 0x3f));
  d[0] = (char)((n == 2 ? 0xc0 : n == 3 ? 0xe0 : 0xf0) | cp);
  return n;
}

/* The string at the position (its '"') decoded into the document: 0, *out
 * and *len, or -1 (syntax error at p->i, or out of memory). */
static int parse_string(parser *p, const char **out, unsigned *len) {
  size_t start = ++p->i, j = start;
  const char *t = p->t;
  while (j < p->n && t[j] != '"' && t[j] != '\\' && (unsigned char)t[j] >= 0x20 && (unsigned char)t[j] < 0x80) j++;
  if (j < p->n && t[j] == '"') { /* plain ASCII: copied as it is */
    char *d = doc_alloc(p, j - start + 1);
    if (!d) return -1;
    memcpy(d, t + start, j - start);
    d[j - start] = '\0';
    *out = d;
    *len = (unsigned)(j - start);
    p->i = j + 1;
    return 0;
  }
  size_t end = j; /* escapes or UTF-8: find the closing quote, the decoded text is no longer */
  while (end < p->n && t[end] != '"') end += t[end] == '\\' ? 2 : 1;
  if (end >= p->n) {
    p->i = p->n;
    return -1;
  }
  char *d = doc_alloc(p, end - start + 1);
  if (!d) return -1;
  size_t k = 0;
  int ok = 1;
  for (j = start; j < end;) {
    unsigned char c = (unsigned char)t[j];
    if (c < 0x20) { /* a raw control character */
      ok = 0;
      break;
    }
    if (c >= 0x80) {
      int m = utf8_length((const unsigned char *)t + j, (const unsigned char *)t + end);
      if (!m) {
        ok = 0;
        break;
      }
      memcpy(d + k, t + j, (size_t)m);
      k += (size_t)m, j += (size_t)m;
      continue;
    }
    if (c != '\\') {
      d[k++] = (char)c, j++;
      continue;
    }
    char e = t[j + 1];
    const char *simple = strchr("\"\\/bfnrt", e);
    if (e && simple) {
      d[k++] = "\"\\/\b\f\n\r\t"[simple - "\"\\/bfnrt"];
      j += 2;
      continue;
    }
    long cp = e == 'u' && end - j >= 6 ? hex4(t + j + 2) : -1;
    /* not hex, \u0000 (jansson: not without JSON_ALLOW_NUL), a lone low surrogate */
    if (cp <= 0 || (cp >= 0xdc00 && cp <= 0xdfff)) {
      ok = 0;
      break;
    }
    j += 6;
    if (cp >= 0xd800 && cp <= 0xdbff) {
      long lo = end - j >= 6 && t[j] == '\\' && t[j + 1] == 'u' ? hex4(t + j + 2) : -1;
      if (lo < 0xdc00 || lo > 0xdfff) {
        ok = 0;
        break;
      }
      cp = 0x10000 + ((cp - 0xd800) << 10) + (lo - 0xdc00);
      j += 6;
    }
    k += (size_t)put_utf8(d + k, (unsigned long)cp);
  }
  if (!ok) {
    p->i = j;
    return -1;
  }
  d[k] = '\0';
  *out = d;
  *len = (unsigned)k;
  p->i = end + 1;
  return 0;
}

/* The number at the position into *x: 0, or -1 (not JSON's number syntax, or beyond the double range). */
static int parse_number(parser *p, double *x) {
  const char *t = p->t;
  size_t s = p->i, j = s;
  if (j < p->n && t[j] == '-') j++;
  if (j >= p->n || t[j] < '0' || t[j] > '9') return -1;
  if (t[j] == '0') j++;
  else
    while (j < p->n && t[j] >= '0' && t[j] <= '9') j++;
  if (j < p->n && t[j] == '.') {
    if (++j >= p->n || t[j] < '0' || t[j] > '9') return -1;
    while (j < p->n && t[j] >= '0' && t[j] <= '9') j++;
  }
  if (j < p->n && (t[j] == 'e' || t[j] == 'E')) {
    j++;
    if (j < p->n && (t[j] == '+' || t[j] == '-')) j++;
    if (j >= p->n || t[j] < '0' || t[j] > '9') return -1;
    while (j < p->n && t[j] >= '0' && t[j] <= '9') j++;
  }
  char buf[64], *num = buf, *end = NULL;
  size_t len = j - s;
  if (len >= sizeof buf && !(num = malloc(len + 1))) {
    p->oom = 1;
    return -1;
  }
  memcpy(num, t + s, len);
  num[len] = '\0';
  if (p->point != '.') { /* strtod reads the locale's decimal point, as jansson's jsonp_strtod allows for */
    char *dot = strchr(num, '.');
    if (dot) *dot = p->point;
  }
  errno = 0;
  *x = strtod(num, &end);
  int bad = (*x == HUGE_VAL || *x == -HUGE_VAL) && errno == ERANGE; /* jansson: real number overflow */
  if (num != buf) free(num);
  if (bad) return -1;
  p->i = j;
  return 0;
}

/* Order of two members by key (qsort). */
static int member_cmp(const void *a, const void *b) {
  return strcmp(((const ks_json_member *)a)->key, ((const ks_json_member *)b)->key);
}

/* 1 when two of the n members share a key. */
static int has_duplicate(parser *p, const ks_json_member *m, unsigned n) {
  if (n <= 16) {
    for (unsigned a = 1; a < n; a++)
      for (unsigned b = 0; b < a; b++)
        if (!strcmp(m[a].key, m[b].key)) return 1;
    return 0;
  }
  ks_json_member *s = malloc(n * sizeof *s);
  if (!s) {
    p->oom = 1;
    return 1;
  }
  memcpy(s, m, n * sizeof *s);
  qsort(s, n, sizeof *s, member_cmp);
  int dup = 0;
  for (unsigned a = 1; a < n && !dup; a++) dup = !strcmp(s[a].key, s[a - 1].key);
  free(s);
  return dup;
}

static int parse_value(parser *p, ks_json *v);

/* The array at the position; 0 or -1. */
static int parse_array(parser *p, ks_json *v) {
  size_t base = p->nval;
  p->i++;
  skip_ws(p);
  if (p->i < p->n && p->t[p->i] == ']') p->i++;
  else
    for (;;) {
      ks_json x;
      if (parse_value(p, &x) || stack_grow(p, (void **)&p->vals, &p->capval, p->nval, sizeof x)) return -1;
      p->vals[p->nval++] = x;
      skip_ws(p);
      char c = p->i < p->n ? p->t[p->i] : '\0';
      p->i++;
      if (c == ']') break;
      if (c != ',') return -1;
    }
  size_t n = p->nval - base;
  if (n > UINT32_MAX) return -1;
  ks_json *items = n ? doc_alloc(p, n * sizeof *items) : NULL;
  if (n && !items) return -1;
  if (n) memcpy(items, p->vals + base, n * sizeof *items);
  p->nval = base;
  v->type = KS_JSON_ARRAY, v->n = (unsigned)n, v->u.items = items;
  return 0;
}

/* The object at the position; 0 or -1. */
static int parse_object(parser *p, ks_json *v) {
  size_t base = p->nmem;
  p->i++;
  skip_ws(p);
  if (p->i < p->n && p->t[p->i] == '}') p->i++;
  else
    for (;;) {
      ks_json_member m;
      unsigned klen;
      skip_ws(p);
      if (p->i >= p->n || p->t[p->i] != '"' || parse_string(p, &m.key, &klen)) return -1;
      skip_ws(p);
      if (p->i >= p->n || p->t[p->i] != ':') return -1;
      p->i++;
      if (parse_value(p, &m.val) || stack_grow(p, (void **)&p->mems, &p->capmem, p->nmem, sizeof m)) return -1;
      p->mems[p->nmem++] = m;
      skip_ws(p);
      char c = p->i < p->n ? p->t[p->i] : '\0';
      p->i++;
      if (c == '}') break;
      if (c != ',') return -1;
    }
  size_t n = p->nmem - base;
  if (n > UINT32_MAX || (n && has_duplicate(p, p->mems + base, (unsigned)n))) return -1; /* no member yet: mems may be NULL */
  ks_json_member *members = n ? doc_alloc(p, n * sizeof *members) : NULL;
  if (n && !members) return -1;
  if (n) memcpy(members, p->mems + base, n * sizeof *members);
  p->nmem = base;
  v->type = KS_JSON_OBJECT, v->n = (unsigned)n, v->u.members = members;
  return 0;
}

/* The literal word at the position as type; 0 or -1. */
static int parse_literal(parser *p, const char *word, unsigned type, ks_json *v) {
  size_t len = strlen(word);
  if (p->n - p->i < len || memcmp(p->t + p->i, word, len)) return -1;
  p->i += len;
  v->type = type, v->n = 0;
  return 0;
}

/* The value at the position (after whitespace) into *v; 0 or -1. */
static int parse_value(parser *p, ks_json *v) {
  skip_ws(p);
  if (p->i >= p->n || p->depth >= MAX_DEPTH) return -1; /* jansson counts every value's depth */
  char c = p->t[p->i];
  if (c == '{' || c == '[') {
    p->depth++;
    int rc = c == '{' ? parse_object(p, v) : parse_array(p, v);
    p->depth--;
    return rc;
  }
  if (c == '"') {
    v->type = KS_JSON_STRING;
    return parse_string(p, &v->u.str, &v->n);
  }
  if (c == 't') return parse_literal(p, "true", KS_JSON_TRUE, v);
  if (c == 'f') return parse_literal(p, "false", KS_JSON_FALSE, v);
  if (c == 'n') return parse_literal(p, "null", KS_JSON_NULL, v);
  v->type = KS_JSON_NUMBER, v->n = 0;
  return parse_number(p, &v->u.num);
}

/* Parse text (json_dom.h). */
int ks_json_parse(const char *text, size_t len, ks_json_doc **doc, size_t *bad) {
  *doc = calloc(1, sizeof **doc);
  if (!*doc) return -1;
  const struct lconv *lc = localeconv();
  parser p = {text, len, 0, *doc, NULL, 0, 0, NULL, 0, 0, 0, 0, lc && lc->decimal_point ? lc->decimal_point[0] : '.'};
  skip_ws(&p);
  int rc = 0;
  if (p.i >= len || (text[p.i] != '{' && text[p.i] != '[')) rc = 1; /* jansson: an array or object at the top */
  else if (parse_value(&p, &(*doc)->root)) rc = p.oom ? -1 : 1;
  else {
    skip_ws(&p);
    if (p.i < len) rc = 1; /* text after the root */
  }
  free(p.vals);
  free(p.mems);
  if (rc) {
    if (bad) *bad = p.i < len ? p.i : len;
    ks_json_free(doc);
  }
  return rc;
}

/* The root value (json_dom.h). */
const ks_json *ks_json_root(const ks_json_doc *doc) { return &doc->root; }

/* Free a document (json_dom.h). */
void ks_json_free(ks_json_doc **doc) {
  if (!*doc) return;
  for (block *b = (*doc)->blocks, *next; b; b = next) {
    next = b->next;
    if (b->mapped) munmap(b, sizeof(block) + b->cap);
    else free(b);
  }
  free(*doc);
  *doc = NULL;
}

/* A member of an object by key (json_dom.h). */
const ks_json *ks_json_object_get(const ks_json *v, const char *key) {
  if (!v || v->type != KS_JSON_OBJECT) return NULL;
  for (unsigned k = 0; k < v->n; k++)
    if (!strcmp(v->u.members[k].key, key)) return &v->u.members[k].val;
  return NULL;
}
