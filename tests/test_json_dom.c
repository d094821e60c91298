/* The loader's JSON parser (scene/json_dom.c) against jansson with the
 * flags it replaces (JSON_REJECT_DUPLICATES | JSON_DECODE_INT_AS_REAL):
 * every input is accepted by both or rejected by both, and where accepted
 * the two trees are equal (types, numbers bit for bit, decoded strings,
 * members in the text's order). Inputs:
 *   edges: numbers (signs, exponents, leading zeros, overflow, underflow),
 *     strings (every escape, \u0000, paired / lone / reversed surrogates, raw
 *     control characters, valid and invalid UTF-8: overlong, surrogates,
 *     above U+10FFFF, cut short), literals, duplicate keys (small and large
 *     objects, nested), depth 2048 / 2049, top-level scalars, trailing text,
 *     trailing commas, NUL bytes (one difference, on purpose: jansson skips a
 *     NUL byte right after a number, json_dom refuses it);
 *   mutations: 20000 random edits (a byte replaced, inserted or deleted, a
 *     span duplicated) of the double pendulum scene, seeded.
 *
 *   test_json_dom edges|mutations SCENE_DIR */
#include <jansson.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene/json_dom.h"
#include "testutil.h"

/* 1 when the jansson value a and our value b are the same. */
static int same(const json_t *a, const ks_json *b) {
  switch (json_typeof(a)) {
    case JSON_NULL: return b->type == KS_JSON_NULL;
    case JSON_TRUE: return b->type == KS_JSON_TRUE;
    case JSON_FALSE: return b->type == KS_JSON_FALSE;
    case JSON_INTEGER: return 0; /* JSON_DECODE_INT_AS_REAL: never */
    case JSON_REAL: {
      double x = json_real_value(a);
      return b->type == KS_JSON_NUMBER && !memcmp(&x, &b->u.num, sizeof x);
    }
    case JSON_STRING:
      return b->type == KS_JSON_STRING && json_string_length(a) == b->n && !memcmp(json_string_value(a), b->u.str, b->n);
    case JSON_ARRAY:
      if (b->type != KS_JSON_ARRAY || json_array_size(a) != b->n) return 0;
      for (size_t i = 0; i < b->n; i++)
        if (!same(json_array_get(a, i), &b->u.items[i])) return 0;
      return 1;
    case JSON_OBJECT: {
      if (b->type != KS_JSON_OBJECT || json_object_size(a) != b->n) return 0;
      size_t k = 0;
      const char *key;
      json_t *val;
      json_object_foreach((json_t *)a, key, val) { /* jansson iterates in insertion order */
        if (strcmp(key, b->u.members[k].key) || !same(val, &b->u.members[k].val)) return 0;
        k++;
      }
      return 1;
    }
  }
  return 0;
}

/* Parse the len bytes of text with both; count a failure when they disagree. Returns 1 if accepted. */
static int compare(const char *label, const char *text, size_t len) {
  json_error_t jerr;
  json_t *a = json_loadb(text, len, JSON_REJECT_DUPLICATES | JSON_DECODE_INT_AS_REAL, &jerr);
  ks_json_doc *b = NULL;
  size_t bad = 0;
  int rc = ks_json_parse(text, len, &b, &bad);
  CHECK(rc >= 0, "%s: out of memory", label);
  CHECK((a != NULL) == (rc == 0), "%s: jansson %s (%s), json_dom %s at byte %zu; text '%.*s'", label,
        a ? "accepts" : "rejects", a ? "" : jerr.text, rc ? "rejects" : "accepts", bad, (int)(len < 200 ? len : 200),
        text);
  if (a && !rc) CHECK(same(a, ks_json_root(b)), "%s: the trees differ; text '%.*s'", label, (int)(len < 200 ? len : 200), text);
  int ok = a != NULL;
  json_decref(a);
  ks_json_free(&b);
  return ok;
}

/* compare() on a NUL-terminated text. */
static int compare_str(const char *text) { return compare(text, text, strlen(text)); }

/* A text of depth nested arrays around 1 (malloc'd). */
static char *nested(int depth) {
  char *t = malloc((size_t)depth * 2 + 2);
  for (int i = 0; i < depth; i++) t[i] = '[', t[depth + 1 + i] = ']';
  t[depth] = '1';
  t[2 * depth + 1] = '\0';
  return t;
}

/* An object of n keys k0..k(n-1), key dup repeated at the end when dup >= 0 (malloc'd). */
static char *wide_object(int n, int dup) {
  size_t cap = (size_t)n * 16 + 64, len = 0;
  char *t = malloc(cap);
  len += (size_t)snprintf(t + len, cap - len, "{");
  for (int i = 0; i < n; i++) len += (size_t)snprintf(t + len, cap - len, "%s\"k%d\": %d", i ? ", " : "", i, i);
  if (dup >= 0) len += (size_t)snprintf(t + len, cap - len, ", \"k%d\": 0", dup);
  snprintf(t + len, cap - len, "}");
  return t;
}

static void test_edges(void) {
  static const char *const texts[] = {
      "[0]", "[-0]", "[1.5e3]", "[1E+2]", "[1e-2]", "[-1.25E-10]", "[01]", "[1.]", "[.5]", "[-]", "[1e]", "[1e+]",
      "[+1]", "[1e400]", "[-1e400]", "[1e-400]", "[123456789012345678901234567890]", "[0.1, 2.2250738585072014e-308]",
      "[\"\"]", "[\"a\\\"b\\\\c\\/d\\be\\ff\\ng\\rh\\ti\"]", "[\"\\u00e9\\u20ac\\uD83D\\uDE00\"]", "[\"\\u0000\"]",
      "[\"\\uD83D\"]", "[\"\\uDE00\"]", "[\"\\uDE00\\uD83D\"]", "[\"\\uD83Dx\"]", "[\"\\uD83D\\u0041\"]", "[\"\\u12\"]",
      "[\"\\uzzzz\"]", "[\"\\x\"]", "[\"\\'\"]", "[\"a\tb\"]", "[\"a\nb\"]", "[\"\x7f\"]", "[\"\xc3\xa9\"]",
      "[\"\xc0\x80\"]", "[\"\xc1\xbf\"]", "[\"\xe0\x80\x80\"]", "[\"\xe0\xa0\x80\"]", "[\"\xed\xa0\x80\"]",
      "[\"\xef\xbf\xbf\"]", "[\"\xf0\x90\x80\x80\"]", "[\"\xf4\x8f\xbf\xbf\"]", "[\"\xf4\x90\x80\x80\"]", "[\"\xf5\x80\x80\x80\"]",
      "[\"\xc3\"]", "[\"\xe2\x82\"]", "[\"\x80\"]", "[\"\xff\"]", "[\"abc", "[true, false, null]", "[tru]", "[nul]",
      "[truex]", "[True]", "{\"a\": 1, \"a\": 2}", "{\"a\": {\"b\": 1, \"b\": 1}}", "{\"a\": 1, \"\\u0061\": 2}",
      "{\"a\": 1, \"b\": 2}", "{}", "[]", "[[], {}]", "{\"a\" 1}", "{\"a\": }", "{\"a\": 1,}", "[1,]", "[,1]", "[1 2]",
      "{1: 2}", "{\"a\": 1} x", "[1] [2]", "1", "\"a\"", "true", "null", "", "   ", " [1] ", "\t\r\n[1]\n", "[1]\f",
      "\xef\xbb\xbf[1]", "{\"a\": [1, {\"b\": [true, {\"c\": \"d\"}]}]}"};
  for (size_t i = 0; i < sizeof texts / sizeof texts[0]; i++) compare_str(texts[i]);
  compare("NUL in a string", "[\"a\0b\"]", 7);
  compare("NUL after the root", "[1]\0", 4);
  /* the one difference, on purpose: jansson skips a NUL byte after a number it reads
   * ahead of (its stream takes a NUL in its buffer for "read more"), json_dom refuses it */
  ks_json_doc *d = NULL;
  CHECK(ks_json_parse("[1\0]", 4, &d, NULL) == 1, "a NUL byte after a number accepted");
  /* jansson counts every value's depth, 2048 at most: 2047 arrays around a number, 2048 around nothing */
  char *t = nested(2047);
  CHECK(compare("2047 arrays around 1", t, strlen(t)), "2047 arrays around 1 not accepted");
  free(t);
  t = nested(2048);
  CHECK(!compare("2048 arrays around 1", t, strlen(t)), "2048 arrays around 1 accepted");
  free(t);
  t = nested(2048);
  memmove(t + 2048, t + 2049, 2049); /* the 1 taken out: 2048 arrays around nothing */
  CHECK(compare("2048 empty arrays", t, strlen(t)), "2048 nested empty arrays not accepted");
  free(t);
  t = nested(2049);
  memmove(t + 2049, t + 2050, 2050);
  CHECK(!compare("2049 empty arrays", t, strlen(t)), "2049 nested empty arrays accepted");
  free(t);
  t = wide_object(1000, -1);
  CHECK(compare("1000 keys", t, strlen(t)), "1000 keys not accepted");
  free(t);
  t = wide_object(1000, 500);
  CHECK(!compare("1000 keys, one twice", t, strlen(t)), "a duplicate of 1000 keys accepted");
  free(t);
  t = wide_object(10, 3);
  CHECK(!compare("10 keys, one twice", t, strlen(t)), "a duplicate of 10 keys accepted");
  free(t);
}

/* splitmix64 */
static uint64_t next(uint64_t *s) {
  uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

static void test_mutations(const char *dir) {
  char *path = tu_strf("%s/double_pendulum.json", dir), *text = tu_slurp(path);
  free(path);
  CHECK(text != NULL, "cannot read double_pendulum.json");
  if (!text) return;
  size_t n = strlen(text);
  CHECK(compare("double_pendulum.json", text, n), "the scene itself is rejected");
  static const char alphabet[] = "{}[]\":,\\ u0e1-.+tfn\xc3\xa9\xed\xa0\x80\xff\t\n";
  char *buf = malloc(2 * n + 8);
  uint64_t seed = 19;
  int accepted = 0;
  for (int trial = 0; trial < 20000; trial++) {
    memcpy(buf, text, n);
    size_t len = n;
    int edits = 1 + (int)(next(&seed) % 3);
    for (int e = 0; e < edits; e++) {
      size_t at = (size_t)(next(&seed) % len);
      char c = alphabet[next(&seed) % (sizeof alphabet - 1)];
      switch (next(&seed) % 4) {
        case 0: buf[at] = c; break;
        case 1: memmove(buf + at + 1, buf + at, len - at), buf[at] = c, len++; break;
        case 2: memmove(buf + at, buf + at + 1, len - at - 1), len--; break;
        default: { /* a short span copied over another place */
          size_t from = (size_t)(next(&seed) % len), k = 1 + (size_t)(next(&seed) % 12);
          if (from + k <= len && at + k <= len) memmove(buf + at, buf + from, k);
        }
      }
    }
    char label[32];
    snprintf(label, sizeof label, "mutation %d", trial);
    accepted += compare(label, buf, len);
  }
  printf("20000 mutations: %d accepted by both, the rest rejected by both\n", accepted);
  CHECK(accepted > 100 && accepted < 19000, "%d accepted: the mutations do not exercise both sides", accepted);
  free(buf);
  free(text);
}

int main(int argc, char **argv) {
  if (argc < 2) return 2;
  if (!strcmp(argv[1], "edges")) test_edges();
  else if (!strcmp(argv[1], "mutations") && argc > 2) test_mutations(argv[2]);
  else return 2;
  printf("%s: %d failure(s)\n", argv[1], tu_failures);
  return tu_failures ? 1 : 0;
}
