/* The values of a sweep's cases (sweep_spec.h): the grid's points, the
 * random samples, and their text. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sweep_spec.h"

/* splitmix64's finaliser. */
static uint64_t mix64(uint64_t x) {
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/* A uniform number in [0, 1) for sample s and key j: splitmix64 of (seed, s, j). */
static double sample_u(uint64_t seed, long s, int j) {
  const uint64_t g = 0x9e3779b97f4a7c15ULL;
  uint64_t x = mix64(seed + g);
  x = mix64(x + g * (uint64_t)(s + 1));
  x = mix64(x + g * (uint64_t)(j + 1));
  return (double)(x >> 11) * 0x1p-53;
}

/* Key j's value in case k (sweep_spec.h): the grid's mixed radix (the last
 * vary key fastest), then the sample. */
json_t *sw_case_value(const sw_spec *sp, long k, int j) {
  long per = sp->nsample ? sp->nsample : 1, g = k / per, s = k % per;
  const sw_key *key = &sp->keys[j];
  if (key->values) {
    long stride = 1;
    for (int i = sp->nvary - 1; i > j; i--) stride *= (long)json_array_size(sp->keys[i].values);
    long idx = (g / stride) % (long)json_array_size(key->values);
    return json_incref(json_array_get(key->values, (size_t)idx));
  }
  double u = sample_u(sp->seed, s, j - sp->nvary);
  if (key->dist == SW_DIST_INT) {
    double x = floor(key->lo + u * (key->hi - key->lo + 1));
    return json_integer((json_int_t)(x > key->hi ? key->hi : x));
  }
  if (key->dist == SW_DIST_LOG) return json_real(exp(log(key->lo) + u * (log(key->hi) - log(key->lo))));
  return json_real(key->lo + u * (key->hi - key->lo));
}

/* The shortest exact text of a number (sweep_spec.h). */
const char *sw_number_text(char *buf, size_t bufsize, double x) {
  for (int prec = 15; prec <= 17; prec++) {
    snprintf(buf, bufsize, "%.*g", prec, x);
    if (strtod(buf, NULL) == x) break;
  }
  return buf;
}

/* A case value as text (sweep_spec.h). */
char *sw_value_text(const json_t *v) {
  char buf[64];
  if (json_is_integer(v)) {
    snprintf(buf, sizeof buf, "%lld", (long long)json_integer_value(v));
    return strdup(buf);
  }
  if (json_is_real(v)) return strdup(sw_number_text(buf, sizeof buf, json_real_value(v)));
  if (json_is_string(v)) return strdup(json_string_value(v));
  if (json_is_true(v)) return strdup("true");
  if (json_is_false(v)) return strdup("false");
  return json_dumps(v, JSON_COMPACT | JSON_ENCODE_ANY);
}
