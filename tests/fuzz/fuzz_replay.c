/* Replay driver for the fuzz harness without libFuzzer (any compiler): feeds
 * each file to LLVMFuzzerTestOneInput (fuzz_scene.c), so every input the
 * fuzzer once kept, and every crash it once found, stays a test.
 *
 *   fuzz_replay [--except NAME]... PATH...
 *
 * A PATH that is a directory stands for its regular files in name order
 * (names starting with '.' left out); --except leaves out files of that base
 * name (reproducers of open bugs, tests/fuzz/open.txt). A crash aborts the
 * process: the last "replay NAME" line on stdout names the input. Prints
 * "fuzz_replay: N inputs" and exits 0 when every input ran; 2 on a file that
 * cannot be read or no input at all. */
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
extern int ks_fuzz_verbose; /* fuzz_scene.c: one line per stage */

#define MAX_EXCEPT 64

static const char *except[MAX_EXCEPT];
static int nexcept;

/* 1 when path's base name is one of the --except names. */
static int excepted(const char *path) {
  const char *base = strrchr(path, '/');
  base = base ? base + 1 : path;
  for (int i = 0; i < nexcept; i++)
    if (!strcmp(base, except[i])) return 1;
  return 0;
}

/* Read a whole file into a malloc'd buffer; NULL on failure. */
static uint8_t *read_all(const char *path, size_t *size) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  size_t cap = 4096, n = 0;
  uint8_t *buf = malloc(cap);
  while (buf) {
    n += fread(buf + n, 1, cap - n, f);
    if (n < cap) break;
    uint8_t *grown = realloc(buf, cap *= 2);
    if (!grown) {
      free(buf);
      buf = NULL;
    } else {
      buf = grown;
    }
  }
  int bad = ferror(f);
  fclose(f);
  if (bad) {
    free(buf);
    return NULL;
  }
  *size = n;
  return buf;
}

/* Replay one file; 0 or -1 when it cannot be read. */
static int replay_file(const char *path) {
  size_t size = 0;
  uint8_t *data = read_all(path, &size);
  if (!data) {
    fprintf(stderr, "fuzz_replay: cannot read %s\n", path);
    return -1;
  }
  printf("replay %s (%zu bytes)\n", path, size);
  fflush(stdout);
  LLVMFuzzerTestOneInput(data, size);
  free(data);
  return 0;
}

static int by_name(const void *a, const void *b) {
  return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Replay path (a file, or a directory's files in name order); adds to *count. -1 on a read error. */
static int replay_path(const char *path, long *count) {
  struct stat st;
  if (stat(path, &st)) {
    fprintf(stderr, "fuzz_replay: cannot stat %s\n", path);
    return -1;
  }
  if (!S_ISDIR(st.st_mode)) {
    if (excepted(path)) return 0;
    if (replay_file(path)) return -1;
    ++*count;
    return 0;
  }
  DIR *d = opendir(path);
  if (!d) {
    fprintf(stderr, "fuzz_replay: cannot open %s\n", path);
    return -1;
  }
  char **names = NULL;
  size_t n = 0, cap = 0;
  int rc = 0;
  for (struct dirent *e; (e = readdir(d));) {
    if (e->d_name[0] == '.') continue;
    if (n == cap) {
      char **grown = realloc(names, (cap = cap ? 2 * cap : 64) * sizeof *names);
      if (!grown) abort();
      names = grown;
    }
    size_t len = strlen(path) + strlen(e->d_name) + 2;
    if (!(names[n] = malloc(len))) abort();
    snprintf(names[n++], len, "%s/%s", path, e->d_name);
  }
  closedir(d);
  if (n) qsort(names, n, sizeof *names, by_name);
  for (size_t i = 0; i < n; i++) {
    if (!rc && stat(names[i], &st) == 0 && S_ISREG(st.st_mode) && !excepted(names[i])) {
      if (replay_file(names[i]))
        rc = -1;
      else
        ++*count;
    }
    free(names[i]);
  }
  free(names);
  return rc;
}

int main(int argc, char **argv) {
  long count = 0;
  int npath = 0;
  ks_fuzz_verbose = 1;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--except") && i + 1 < argc) {
      if (nexcept == MAX_EXCEPT) {
        fprintf(stderr, "fuzz_replay: more than %d --except names\n", MAX_EXCEPT);
        return 2;
      }
      except[nexcept++] = argv[++i];
      continue;
    }
    npath++;
    if (replay_path(argv[i], &count)) return 2;
  }
  if (!npath || !count) {
    fprintf(stderr, "usage: fuzz_replay [--except NAME]... PATH... (no input replayed)\n");
    return 2;
  }
  printf("fuzz_replay: %ld inputs\n", count);
  return 0;
}
