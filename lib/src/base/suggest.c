/* Did-you-mean for names (kanesim/status.h): the closest known name to a word. */
#include "kanesim/status.h"

#include <ctype.h>
#include <string.h>
#include <strings.h>

/* Restricted Damerau-Levenshtein distance of a and b, case-insensitive,
 * both at most 63 characters (longer: a large number). */
static int edit_distance(const char *a, const char *b) {
  size_t n = strlen(a), m = strlen(b);
  if (n > 63 || m > 63) return 1000;
  int d[64][64];
  for (size_t i = 0; i <= n; i++) d[i][0] = (int)i;
  for (size_t j = 0; j <= m; j++) d[0][j] = (int)j;
  for (size_t i = 1; i <= n; i++)
    for (size_t j = 1; j <= m; j++) {
      int ca = tolower((unsigned char)a[i - 1]), cb = tolower((unsigned char)b[j - 1]);
      int v = d[i - 1][j - 1] + (ca != cb);
      if (d[i - 1][j] + 1 < v) v = d[i - 1][j] + 1;
      if (d[i][j - 1] + 1 < v) v = d[i][j - 1] + 1;
      if (i > 1 && j > 1 && ca == tolower((unsigned char)b[j - 2]) && tolower((unsigned char)a[i - 2]) == cb &&
          d[i - 2][j - 2] + 1 < v)
        v = d[i - 2][j - 2] + 1;
      d[i][j] = v;
    }
  return d[n][m];
}

/* The closest name to word, NULL if none is a likely typo. */
const char *ks_suggest_name(const char *word, const char *const *names, int n) {
  const char *best = NULL, *prefix_of = NULL;
  int best_d = 1000, nprefix = 0;
  size_t wl = strlen(word);
  for (int i = 0; i < n; i++) {
    int d = edit_distance(word, names[i]);
    if (d < best_d) best_d = d, best = names[i];
    if (wl >= 2 && wl < strlen(names[i]) && !strncasecmp(word, names[i], wl)) nprefix++, prefix_of = names[i];
  }
  if (nprefix == 1 && wl >= 3) return prefix_of; /* --form: --formulation, not --force */
  if (best && best_d <= (strlen(best) <= 4 ? 1 : 2)) return best;
  return nprefix == 1 ? prefix_of : NULL;
}
