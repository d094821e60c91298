/* ks_version() against the headers' version macros. */
#include <stdio.h>
#include <string.h>

#include "kanesim/version.h"

int main(void) {
  char want[64];
  snprintf(want, sizeof want, "%d.%d.%d", KANESIM_VERSION_MAJOR, KANESIM_VERSION_MINOR, KANESIM_VERSION_PATCH);
  if (strcmp(ks_version(), KANESIM_VERSION_STRING) || strcmp(want, KANESIM_VERSION_STRING)) {
    fprintf(stderr, "FAIL: ks_version() %s, headers %s, macros %s\n", ks_version(), KANESIM_VERSION_STRING, want);
    return 1;
  }
  printf("test_version: ok (%s)\n", ks_version());
  return 0;
}
