/* The JSON path locator (scene/json_locate.c) on texts whose positions are
 * counted by hand: nested arrays and objects, keys with escapes (\", \\, \n,
 * \u00e9, a surrogate pair) against the decoded keys of the messages' paths,
 * a key holding '.' and one holding '[', multibyte characters before a value
 * (the column counts characters), tabs and CRLF, missing parts (the deepest
 * value that exists, return 0), a path cut short with "...", and text that
 * is no JSON value (-1).
 *
 *   test_json_locate */
#include <stdio.h>
#include <string.h>

#include "scene/json_locate.h"
#include "testutil.h"

/* ks_json_locate(text, path) returns rc at line:col. */
static void expect(const char *text, const char *path, int rc, int line, int col) {
  int l = -7, c = -7;
  int got = ks_json_locate(text, strlen(text), path, &l, &c);
  printf("%-28s -> %d at %d:%d (expected %d at %d:%d)\n", path, got, l, c, rc, line, col);
  CHECK(got == rc, "'%s': returned %d, expected %d", path, got, rc);
  if (rc >= 0) CHECK(l == line && c == col, "'%s': at %d:%d, expected %d:%d", path, l, c, line, col);
}

int main(void) {
  /* counted by hand and by an independent recursive parser (Python's json.decoder.scanstring
   * and raw_decode, recording each value's character offset by path) */
  const char *t1 = "{\"a\": [1, [2, {\"b\": \"x\"}], {}],\n"
                   "\t\"c\": {\"d\": null, \"e\": [true, false]},\n"
                   "  \"k\\\"q\\\\\": 5, \"\\u00e9t\\u00e9\": 6, \"x.y\": 7, \"x\": {\"y\": 8},\r\n"
                   "  \"\xc3\xa4\xc3\xb6\": \"\xe2\x82\xac\xe2\x82\xac\", \"z[0]\": 9, \"nl\\nkey\": [10],\n"
                   "  \"\\ud83d\\ude00\": {\"deep\": [[], [0, 1, {\"v\": -1.5e3}]]}}\n";
  expect(t1, "a", 1, 1, 7);
  expect(t1, "a[0]", 1, 1, 8);
  expect(t1, "a[1]", 1, 1, 11);
  expect(t1, "a[1][1].b", 1, 1, 21);
  expect(t1, "a[2]", 1, 1, 28);
  expect(t1, "c.e[1]", 1, 2, 31);         /* a tab is one column */
  expect(t1, "c.d", 1, 2, 13);
  expect(t1, "k\"q\\", 1, 3, 13);         /* escaped quote and backslash in the key */
  expect(t1, "\xc3\xa9t\xc3\xa9", 1, 3, 33); /* \u00e9t\u00e9 = été */
  expect(t1, "x.y", 1, 3, 43);            /* the key "x.y" is longer than "x", so it wins */
  expect(t1, "x", 1, 3, 51);
  expect(t1, "\xc3\xa4\xc3\xb6", 1, 4, 9);   /* after CRLF; raw UTF-8 keys */
  expect(t1, "z[0]", 1, 4, 23);           /* a key holding '[' */
  expect(t1, "nl\nkey[0]", 1, 4, 38);
  expect(t1, "\xf0\x9f\x98\x80.deep[1][2].v", 1, 5, 46);
  /* missing parts: the deepest value that exists */
  expect(t1, "a[7]", 0, 1, 7);
  expect(t1, "c.missing", 0, 2, 7);
  expect(t1, "c.d.e", 0, 2, 13);          /* null has no keys */
  expect(t1, "a.b", 0, 1, 7);             /* an array has no keys */
  expect(t1, "c[0]", 0, 2, 7);            /* an object has no elements */
  expect(t1, "\xf0\x9f\x98\x80.deep[1][2].verylongkeyth...", 0, 5, 40);
  expect(t1, "top level", 0, 1, 1);
  expect("  \n  [1, 2]", "[1]", 1, 2, 7);
  expect(" \n ", "a", -1, 0, 0);
  return tu_failures ? 1 : 0;
}
