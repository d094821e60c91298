/* A small tokenizer that walks valid JSON text to the value at a JSON path
 * (json_locate.h): object keys decoded (escapes, \u surrogate pairs) and
 * compared with the path's next key, array elements counted, every other
 * value skipped without being parsed. Linear in the text before the value. */
#include "scene/json_locate.h"

#include <stdlib.h>
#include <string.h>

#include "base/text.h"

/* Longest key compared; a longer one cannot be in a message's path. */
#define KEY_MAX (KS_PATH_LEN + 8)

/* The text being walked. */
typedef struct {
  const char *t;
  size_t n, i; /* length, position */
} scanner;

/* The byte at the position, '\0' past the end. */
static char peek(const scanner *s) { return s->i < s->n ? s->t[s->i] : '\0'; }

/* Skip JSON whitespace. */
static void skip_ws(scanner *s) {
  while (s->i < s->n && (s->t[s->i] == ' ' || s->t[s->i] == '\t' || s->t[s->i] == '\n' || s->t[s->i] == '\r'))
    s->i++;
}

/* Value of 4 hex digits at t (which has them: the text is valid JSON). */
static unsigned hex4(const char *t) {
  unsigned v = 0;
  for (int k = 0; k < 4; k++) {
    char c = t[k];
    v = v * 16 + (unsigned)(c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c - 'A' + 10);
  }
  return v;
}

/* Append code point cp as UTF-8 to buf (cap bytes, *len used); *fits 0 when it does not fit. */
static void put_utf8(char *buf, size_t cap, size_t *len, int *fits, unsigned cp) {
  unsigned char b[4];
  int n = cp < 0x80 ? 1 : cp < 0x800 ? 2 : cp < 0x10000 ? 3 : 4;
  if (n == 1) b[0] = (unsigned char)cp;
  else {
    for (int k = n - 1; k > 0; k--, cp >>= 6) b[k] = (unsigned char)(0x80 | (cp & 0x3f));
    b[0] = (unsigned char)((n == 2 ? 0xc0 : n == 3 ? 0xe0 : 0xf0) | cp);
  }
  if (*len + (size_t)n > cap) {
    *fits = 0;
    return;
  }
  memcpy(buf + *len, b, (size_t)n);
  *len += (size_t)n;
}

/* Read the string at the position (at its '"') past its closing quote; when
 * buf is not NULL decode it there (cap bytes; *len its length, *fits 0 when
 * it is longer). */
static void read_string(scanner *s, char *buf, size_t cap, size_t *len, int *fits) {
  size_t n = 0;
  int ok = 1;
  for (s->i++; s->i < s->n && s->t[s->i] != '"'; s->i++) {
    char c = s->t[s->i];
    unsigned cp = (unsigned char)c;
    if (c == '\\' && s->i + 1 < s->n) {
      c = s->t[++s->i];
      cp = c == 'n' ? '\n' : c == 't' ? '\t' : c == 'r' ? '\r' : c == 'b' ? '\b' : c == 'f' ? '\f' : (unsigned char)c;
      if (c == 'u' && s->i + 4 < s->n) {
        cp = hex4(s->t + s->i + 1);
        s->i += 4;
        if (cp >= 0xd800 && cp < 0xdc00 && s->i + 6 < s->n && s->t[s->i + 1] == '\\' && s->t[s->i + 2] == 'u') {
          unsigned lo = hex4(s->t + s->i + 3);
          if (lo >= 0xdc00 && lo < 0xe000) cp = 0x10000 + ((cp - 0xd800) << 10) + (lo - 0xdc00), s->i += 6;
        }
        if (buf) put_utf8(buf, cap, &n, &ok, cp);
        continue;
      }
    }
    if (buf && n < cap) buf[n++] = (char)cp; /* a raw byte (UTF-8 as written) or a one-letter escape */
    else if (buf) ok = 0;
  }
  s->i++; /* the closing quote */
  if (len) *len = n;
  if (fits) *fits = ok;
}

/* Skip the value at the position (an object or array with what it holds). */
static void skip_value(scanner *s) {
  char c = peek(s);
  if (c == '"') {
    read_string(s, NULL, 0, NULL, NULL);
    return;
  }
  if (c != '{' && c != '[') { /* number, true, false, null */
    while (s->i < s->n && !strchr(",]} \t\r\n", s->t[s->i])) s->i++;
    return;
  }
  size_t depth = 0;
  do {
    c = peek(s);
    if (c == '"') {
      read_string(s, NULL, 0, NULL, NULL);
      continue;
    }
    if (c == '{' || c == '[') depth++;
    else if (c == '}' || c == ']') depth--;
    s->i++;
  } while (depth && s->i < s->n);
}

/* In the object at position at, the member whose key is the longest that
 * rest starts with (followed by '.', '[' or its end): 1, its value's position
 * in *found and the key's length in *klen; 0 when no key fits. */
static int object_member(scanner *s, size_t at, const char *rest, size_t *klen, size_t *found) {
  size_t rlen = strlen(rest);
  long best = -1;
  char key[KEY_MAX];
  s->i = at + 1;
  for (;;) {
    skip_ws(s);
    if (peek(s) != '"') break; /* '}' or the end */
    size_t kl;
    int fits;
    read_string(s, key, sizeof key, &kl, &fits);
    skip_ws(s);
    s->i++; /* ':' */
    skip_ws(s);
    if (fits && kl <= rlen && (long)kl > best && !memcmp(rest, key, kl) && strchr(".[", rest[kl]))
      best = (long)kl, *found = s->i;
    skip_value(s);
    skip_ws(s);
    if (peek(s) != ',') break;
    s->i++;
  }
  if (best < 0) return 0;
  *klen = (size_t)best;
  return 1;
}

/* In the array at position at, element k: 1 and its position in *found, or 0. */
static int array_element(scanner *s, size_t at, unsigned long k, size_t *found) {
  s->i = at + 1;
  for (unsigned long idx = 0;; idx++) {
    skip_ws(s);
    if (peek(s) == ']' || s->i >= s->n) return 0;
    if (idx == k) {
      *found = s->i;
      return 1;
    }
    skip_value(s);
    skip_ws(s);
    if (peek(s) != ',') return 0;
    s->i++;
  }
}

/* Line and UTF-8 character column (1-based) of byte offset at (json_locate.h). */
void ks_json_offset_position(const char *t, size_t at, int *line, int *col) {
  int l = 1, c = 1;
  for (size_t i = 0; i < at; i++) {
    if (t[i] == '\n') l++, c = 1;
    else if (((unsigned char)t[i] & 0xc0) != 0x80) c++;
  }
  *line = l;
  *col = c;
}

/* The value at path in text (json_locate.h). */
int ks_json_locate(const char *text, size_t len, const char *path, int *line, int *col) {
  scanner s = {text, len, 0};
  skip_ws(&s);
  if (s.i >= len) return -1;
  size_t at = s.i;
  const char *p = path;
  int whole = 1;
  for (int first = 1; *p; first = 0) {
    size_t found = 0;
    if (*p == '[') {
      char *end = NULL;
      unsigned long k = strtoul(p + 1, &end, 10);
      if (end == p + 1 || *end != ']' || text[at] != '[' || !array_element(&s, at, k, &found)) {
        whole = 0;
        break;
      }
      p = end + 1;
    } else {
      if (!first && *p++ != '.') { /* a key follows '.' (the first one stands alone) */
        whole = 0;
        break;
      }
      size_t klen = 0;
      if (text[at] != '{' || !object_member(&s, at, p, &klen, &found)) {
        whole = 0;
        break;
      }
      p += klen;
    }
    at = found;
  }
  ks_json_offset_position(text, at, line, col);
  return whole;
}
