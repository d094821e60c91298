/* The scene loader's JSON tree: one pass over the text into values packed in
 * a few large blocks (no allocation per value, no hash table per object),
 * accepting exactly what jansson accepts with the loader's flags
 * (JSON_REJECT_DUPLICATES | JSON_DECODE_INT_AS_REAL: valid UTF-8, no raw
 * control characters, no \u0000, paired surrogates, no duplicate key, depth
 * at most 2048 values deep, numbers within the double range; one difference:
 * a NUL byte, which jansson skips after a number, is refused). On `kanesim
 * check` of gen chain --n 100000 (32 MB) jansson's tree took ~300 MB and 2 s,
 * this one ~75 MB and 0.26 s. Malformed text is only detected here: the
 * loader asks jansson for the message. */
#ifndef KANESIM_JSON_DOM_H
#define KANESIM_JSON_DOM_H

#include <stddef.h>

typedef enum { KS_JSON_NULL, KS_JSON_FALSE, KS_JSON_TRUE, KS_JSON_NUMBER, KS_JSON_STRING, KS_JSON_ARRAY, KS_JSON_OBJECT } ks_json_type;

typedef struct ks_json_member ks_json_member;

/* A value. */
typedef struct ks_json {
  unsigned type; /* ks_json_type */
  unsigned n;    /* a string's bytes, an array's elements, an object's members */
  union {
    double num;                      /* KS_JSON_NUMBER */
    const char *str;                 /* KS_JSON_STRING: NUL-terminated UTF-8 */
    const struct ks_json *items;     /* KS_JSON_ARRAY: (n) */
    const ks_json_member *members;   /* KS_JSON_OBJECT: (n) in the text's order */
  } u;
} ks_json;

/* An object's member. */
struct ks_json_member {
  const char *key; /* NUL-terminated UTF-8 */
  ks_json val;
};

/* A parsed text: its root and the blocks holding every value. */
typedef struct ks_json_doc ks_json_doc;

/* Parse len bytes of text. Returns 0 and *doc, 1 when the text is not valid
 * JSON (*bad: the byte offset where that was found), or -1 when out of memory. */
int ks_json_parse(const char *text, size_t len, ks_json_doc **doc, size_t *bad);

/* The root value of doc. */
const ks_json *ks_json_root(const ks_json_doc *doc);

/* Free doc and set the pointer to NULL. */
void ks_json_free(ks_json_doc **doc);

/* Member key of object v, NULL when absent (or v is not an object). */
const ks_json *ks_json_object_get(const ks_json *v, const char *key);

/* jansson's accessors, for the loader's field readers. */
static inline int ks_json_is_object(const ks_json *v) { return v->type == KS_JSON_OBJECT; }
static inline int ks_json_is_array(const ks_json *v) { return v->type == KS_JSON_ARRAY; }
static inline int ks_json_is_string(const ks_json *v) { return v->type == KS_JSON_STRING; }
static inline int ks_json_is_number(const ks_json *v) { return v->type == KS_JSON_NUMBER; }
static inline int ks_json_is_true(const ks_json *v) { return v->type == KS_JSON_TRUE; }
static inline int ks_json_is_boolean(const ks_json *v) { return v->type == KS_JSON_TRUE || v->type == KS_JSON_FALSE; }
/* Elements of an array (0 for another value). */
static inline size_t ks_json_array_size(const ks_json *v) { return v->type == KS_JSON_ARRAY ? v->n : 0; }
/* Element i of an array (i < its size). */
static inline const ks_json *ks_json_array_get(const ks_json *v, size_t i) { return &v->u.items[i]; }
static inline double ks_json_number_value(const ks_json *v) { return v->type == KS_JSON_NUMBER ? v->u.num : 0.0; }
static inline const char *ks_json_string_value(const ks_json *v) { return v->type == KS_JSON_STRING ? v->u.str : NULL; }

#endif
